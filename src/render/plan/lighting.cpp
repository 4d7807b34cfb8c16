// The lighting effects' per-photo part and the pieces the shadows and shafts passes share with
// it (plan/lighting.h). The method of each piece is in include/sunshift/lighting/ and in the
// comments of lighting.h; what is here is the wiring and the light shafts' march.
#include "render/plan/lighting.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <sunshift/core/parallel.h>
#include <sunshift/core/rng.h>
#include <sunshift/core/timer.h>

#include "imaging/filters.h"
#include "imaging/pyramid.h"

namespace sunshift::render {

CloudCasters::CloudCasters(const RelightPlan::Data& p, const RelightSettings& s) {
    const std::string& mode = p.clouds_mode;
    if (mode == "off" || mode == "remove" || !p.cloud_noise) return;
    const double R = p.sky->luts().model.bottom_radius, alt = s.sky.altitude_m;
    const CloudSettings& cs = s.clouds;
    const bool has_mask = !p.scene->cloud_mask.empty() && !p.cloud_light_cover.empty();
    if ((mode == "keep" || mode == "add" || mode == "paper") && has_mask) {
        photo.emplace(p.caster_cover.empty() ? p.cloud_light_cover : p.caster_cover, p.camera_settings, p.w, p.h);
        photo->set_outside(0.0f);  // the photo shows no cloud beyond its frame
        if (mode != "paper" && p.slab_noise) {
            clouds::CloudVolumeSettings vs = cs.volume;
            vs.detail_distance_m = 0;
            slab.emplace(*p.slab_noise, vs, R, alt);
        } else {
            volume.emplace(*p.cloud_noise, cs.volume, R, alt);
        }
        list.push_back({slab ? &*slab : &*volume, &*photo});
    }
    if (mode == "add" || mode == "procedural") {
        if (!volume) volume.emplace(*p.cloud_noise, cs.volume, R, alt);
        if (mode == "add" && !p.added_mask.empty()) {
            added.emplace(p.added_light_cover, p.camera_settings, p.w, p.h);
            added->set_outside(0.0f);
        } else
            added.emplace(*p.cloud_noise, cs.volume, cs.coverage);
        list.push_back({&*volume, &*added});
    }
}

lighting::LightingSettings lighting_at_scale(const lighting::LightingSettings& settings, int scale) {
    lighting::LightingSettings l = settings;
    if (scale <= 1) return l;
    l.shadow.map_size = std::max(256, settings.shadow.map_size / scale);
    l.shadow.cloud_map_size = std::max(32, settings.shadow.cloud_map_size / 2);
    l.shadow.cloud_steps = std::max(8, settings.shadow.cloud_steps / 2);
    l.shaft.steps = std::max(8, settings.shaft.steps / 2);
    return l;
}

std::vector<glm::vec3> cloud_fit_points(const RelightPlan::Data& p) {
    std::vector<glm::vec3> pts;
    const lighting::SceneGeometry& g = p.geometry;
    for (int y = 0; y < g.h; y += 8)
        for (int x = 0; x < g.w; x += 8)
            if (g.valid[std::size_t(y) * std::size_t(g.w) + std::size_t(x)]) {
                const float* q = g.position.pixel(x, y);
                pts.emplace_back(q[0], q[1], q[2]);
            }
    pts.emplace_back(0.0f, 0.0f, 0.0f);
    for (int j = 0; j <= 8; ++j)
        for (int i = 0; i <= 8; ++i) {
            const glm::dvec3 v = p.camera.direction(p.w * i / 8.0, p.h * j / 8.0);
            pts.emplace_back(glm::vec3(v * p.shaft_far_m));
        }
    return pts;
}

void sun_visibility(const RelightPlan::Data& p, const lighting::ShadowMap* terrain,
                    const lighting::CloudShadowMap* clouds, const ExecContext& ctx, ImageF& out, ImageF& vis,
                    ImageF& tmp) {
    const lighting::SceneGeometry& g = p.geometry;
    imaging::ensure_size(vis, p.w, p.h, 1);
    if (g.w != p.w || g.h != p.h) {
        imaging::ensure_size(out, p.w, p.h, 1);
        std::fill(out.data().begin(), out.data().end(), 1.0f);
        return;
    }
    constexpr float kNone = -1.0f;
    const float cap = float(0.9 * p.scene->settings.depth.max_distance_m);
    parallel_tiles(Roi{0, 0, p.w, p.h}, ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y)
            for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                // The top two rows of a surface under the sky are its silhouette: mixed depth, a
                // normal across the edge; they take the visibility below them (one pixel's line
                // of other light drew the skyline in the frame).
                auto surface = [&](int yy) { return yy < 0 || g.valid[std::size_t(yy) * std::size_t(g.w) + std::size_t(x)] != 0; };
                // The depth prior's cap (ground at the horizon, at max_distance) is no surface
                // either: a row of points 20 km off, lit past every occluder, drew a bright line
                // along the horizon.
                // Nor is the band within 1 degree under the horizon: the ground-plane prior puts
                // whatever is there (the foot of a treeline, distant hills) 100 m to 20 km off,
                // past the occluders just above it, and its thin lit band showed as a line.
                const float* q0 = g.position.pixel(x, y);
                const float dz = q0[2] / std::max(1e-3f, std::sqrt(q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2]));
                if (!surface(y) || !surface(y - 1) || !surface(y - 2) || p.scene->depth.at(x, y, 0) >= cap ||
                    (dz < 0.0f && dz > -0.0175f)) {
                    vis.at(x, y, 0) = kNone;
                    continue;
                }
                const float* q = g.position.pixel(x, y);
                const float* n = g.normal.pixel(x, y);
                const bool has_n = n[0] != 0.0f || n[1] != 0.0f || n[2] != 0.0f;
                float v = terrain ? terrain->visibility(q, has_n ? n : nullptr) : 1.0f;
                if (clouds && v > 0.0f) v *= clouds->transmittance(q);
                vis.at(x, y, 0) = v;
            }
    });
    // Pixels without a surface: the nearest surface pixel below (the foreground lies under
    // the sky), else above, else 1. Row sweeps over blocks of columns, a carry per column
    // (cache-friendly; exact in any order).
    constexpr int kCols = 128;
    imaging::parallel_ranges((p.w + kCols - 1) / kCols, ctx, [&](int b0, int b1) {
        const int xa = b0 * kCols, xb = std::min(p.w, b1 * kCols);
        std::vector<float> carry(std::size_t(xb - xa), kNone);
        for (int y = p.h - 1; y >= 0; --y) {
            float* v = vis.row(y);
            for (int x = xa; x < xb; ++x) {
                float& c = carry[std::size_t(x - xa)];
                if (v[x] != kNone) c = v[x];
                else v[x] = c;
            }
        }
        std::fill(carry.begin(), carry.end(), kNone);
        for (int y = 0; y < p.h; ++y) {
            float* v = vis.row(y);
            for (int x = xa; x < xb; ++x) {
                float& c = carry[std::size_t(x - xa)];
                if (v[x] != kNone) c = v[x];
                else v[x] = c != kNone ? c : 1.0f;
            }
        }
    });
    // A box of radius h / 300 each way: the depth's errors come as thin bands of other light
    // (the foot of a treeline the ground prior puts far off); spread, they do not draw lines.
    const int r = std::max(1, p.h / 300);
    imaging::box_filter(vis, r, ctx, tmp, out);
}

namespace {

// In-scatter from the camera to distance t along the view rays of image nodes every kStep
// pixels, at kBins distances log-spaced over [near, far], plus the whole ray (the sky's
// radiance) in the last slot: (kBins + 1) x 3 floats a node, render units.
struct InScatterTable {
    static constexpr int kStep = 48, kBins = 17;
    int gw = 0, gh = 0;
    double near = 1, far = 1;
    ImageF values;

    InScatterTable(const RelightPlan::Data& p, const glm::dvec3& sun, double near_m, double far_m, const ExecContext& ctx)
        : near(near_m), far(far_m) {
        gw = (p.w + kStep - 1) / kStep + 1;
        gh = (p.h + kStep - 1) / kStep + 1;
        values = ImageF(gw, gh, (kBins + 1) * 3);
        parallel_tiles(Roi{0, 0, gw, gh}, ctx, [&](const Tile& t) {
            for (int j = t.roi.y0; j < t.roi.y1; ++j)
                for (int i = t.roi.x0; i < t.roi.x1; ++i) {
                    const glm::dvec3 v = p.camera.direction(std::min<double>(p.w, i * kStep), std::min<double>(p.h, j * kStep));
                    float* o = values.pixel(i, j);
                    for (int b = 0; b < kBins; ++b) {
                        const double d = near * std::pow(far / near, double(b) / (kBins - 1));
                        atmosphere::Rgb tr;
                        const atmosphere::Rgb l = p.sky->sky_radiance_to_point(p.camera_pos, p.camera_pos + d * v, sun, &tr);
                        for (int c = 0; c < 3; ++c) o[3 * b + c] = float(l[c]);
                    }
                    const atmosphere::Rgb total = p.sky->sky_radiance(p.camera_pos, v, sun);
                    for (int c = 0; c < 3; ++c) o[3 * kBins + c] = float(std::max(total[c], double(o[3 * (kBins - 1) + c])));
                }
        });
    }

    // The node values bilinear at pixel (x, y): (kBins + 1) x 3 floats into out.
    void at(int x, int y, float* out) const {
        const float fx = std::min(float(x) / kStep, float(gw - 1)), fy = std::min(float(y) / kStep, float(gh - 1));
        const int x0 = std::min(int(fx), gw - 2), y0 = std::min(int(fy), gh - 2);
        const float tx = fx - float(x0), ty = fy - float(y0);
        const float *a = values.pixel(x0, y0), *b = values.pixel(x0 + 1, y0), *c = values.pixel(x0, y0 + 1),
                    *d = values.pixel(x0 + 1, y0 + 1);
        for (int k = 0; k < (kBins + 1) * 3; ++k) {
            const float top = a[k] + tx * (b[k] - a[k]), bot = c[k] + tx * (d[k] - c[k]);
            out[k] = top + ty * (bot - top);
        }
    }
};

}  // namespace

ImageF shaft_keep(const RelightPlan::Data& p, const glm::dvec3& sun, const lighting::ShadowMap* terrain,
                  const lighting::CloudShadowMap* clouds, const lighting::ShaftSettings& st, std::uint64_t seed,
                  std::uint32_t frame, const ExecContext& ctx) {
    const int k = p.shaft_step;
    const int gw = (p.w + k - 1) / k, gh = (p.h + k - 1) / k;
    ImageF keep(gw, gh, 3, 1.0f);
    if (p.shaft_far_m <= st.near_m || (!terrain && !clouds)) return keep;
    const double near = st.near_m, far = p.shaft_far_m;
    const InScatterTable table(p, sun, near, far, ctx);
    const ImageF& alpha = p.scene->sky_alpha;
    const int n = st.steps;
    const double log_ratio = std::log(far / near);
    const float max_loss = float(st.max_loss);
    const double eye_m = p.scene->settings.depth.camera_height_m;
    // The segments' boundaries, log-spaced over [near, far], and their table bins.
    std::vector<float> bound_t(std::size_t(n) + 1), bound_w(std::size_t(n) + 1);
    std::vector<int> bound_bin(std::size_t(n) + 1);
    for (int b = 0; b <= n; ++b) {
        bound_t[std::size_t(b)] = float(near * std::exp(log_ratio * b / n));
        const double fb = double(b) / n * (InScatterTable::kBins - 1);
        bound_bin[std::size_t(b)] = std::min(int(fb), InScatterTable::kBins - 2);
        bound_w[std::size_t(b)] = float(fb - bound_bin[std::size_t(b)]);
    }
    const double step_ratio = std::exp(log_ratio / n);
    parallel_tiles(Roi{0, 0, gw, gh}, ctx, [&](const Tile& t) {
        float s_node[(InScatterTable::kBins + 1) * 3];
        for (int j = t.roi.y0; j < t.roi.y1; ++j)
            for (int i = t.roi.x0; i < t.roi.x1; ++i) {
                const int x = std::min(p.w - 1, i * k + k / 2), y = std::min(p.h - 1, j * k + k / 2);
                if (alpha.at(x, y, 0) <= 0.02f) continue;  // foreground: no shafts drawn
                table.at(x, y, s_node);
                const glm::dvec3 v = p.camera.direction(x + 0.5, y + 0.5);
                // The ray ends at the reach or, looking down (haze over a valley the sky mask
                // holds), where it meets the depth prior's ground plane: no air below it to
                // scatter. Not at the pixel's cloud: the mask's clouds and clear patches then
                // drew the mask's pattern into the shafts (the loss is the clear sky's share,
                // and a cloud pixel's in-scatter behind its cloud is the mask's guess anyway).
                double t_end = far;
                if (v.z < 0.0) t_end = std::min(t_end, std::max(near, eye_m / -v.z));
                const float jitter = rng_for(seed, StageId::shafts, x, y, 0, frame).uniform();
                // S at distance t from the table's bins (linear in log t); the segment
                // boundaries' bins are precomputed, only a segment cut by t_end needs the log.
                auto s_bin = [&](int b0, float w, float out[3]) {
                    for (int c = 0; c < 3; ++c) out[c] = s_node[3 * b0 + c] + w * (s_node[3 * (b0 + 1) + c] - s_node[3 * b0 + c]);
                };
                auto s_at = [&](double tb, float out[3]) {
                    const double fb = std::log(tb / near) / log_ratio * (InScatterTable::kBins - 1);
                    const int b0 = std::clamp(int(fb), 0, InScatterTable::kBins - 2);
                    s_bin(b0, float(std::clamp(fb - b0, 0.0, 1.0)), out);
                };
                const float rj = float(std::pow(step_ratio, double(jitter)));  // the jittered point: ta rj
                float loss[3] = {0, 0, 0}, s_prev[3];
                s_bin(bound_bin[0], bound_w[0], s_prev);
                for (int st_i = 0; st_i < n; ++st_i) {
                    const float ta = bound_t[std::size_t(st_i)];
                    if (double(ta) >= t_end) break;
                    const bool cut = double(bound_t[std::size_t(st_i) + 1]) > t_end;
                    const float tm = std::min(ta * rj, float(t_end));
                    const float q[3] = {float(v.x) * tm, float(v.y) * tm, float(v.z) * tm};
                    float vis = terrain ? terrain->visibility_point(q) : 1.0f;
                    if (clouds && vis > 0.0f) vis *= clouds->transmittance(q);
                    float s_next[3];
                    if (cut)
                        s_at(t_end, s_next);
                    else
                        s_bin(bound_bin[std::size_t(st_i) + 1], bound_w[std::size_t(st_i) + 1], s_next);
                    for (int c = 0; c < 3; ++c) {
                        loss[c] += (1.0f - vis) * std::max(0.0f, s_next[c] - s_prev[c]);
                        s_prev[c] = s_next[c];
                    }
                }
                float* o = keep.pixel(i, j);
                for (int c = 0; c < 3; ++c) {
                    const float total = s_node[3 * InScatterTable::kBins + c];
                    o[c] = total > 0.0f ? 1.0f - std::min(max_loss, loss[c] / total) : 1.0f;
                }
            }
    });
    return keep;
}

float halo_free(const RelightPlan::Data& p, int x, int y) {
    if (!p.has_cloud_halo || p.cloud_split.empty()) return 1.0f;
    constexpr int k = RelightPlan::Data::kSmallFactor;
    const int i = std::min(p.cloud_split.width() - 1, x / k), j = std::min(p.cloud_split.height() - 1, y / k);
    const float cover = p.cloud_split.at(i, j, 0), halo = p.cloud_split.at(i, j, 1);
    return cover > 1e-6f ? std::clamp((cover - halo) / cover, 0.0f, 1.0f) : 1.0f;
}

void plan_caster_cover(RelightPlan::Data& p) {
    p.caster_cover = ImageF();
    if (p.has_cloud_halo && !p.cloud_light_cover.empty() && !p.cloud_split.empty()) {
        // The light cover's blocks map onto the split's 1/4-size grid by their frame pixels.
        p.caster_cover = p.cloud_light_cover;
        const int cw = p.caster_cover.width(), ch = p.caster_cover.height();
        for (int j = 0; j < ch; ++j)
            for (int i = 0; i < cw; ++i) {
                const int si = std::min(p.cloud_split.width() - 1, i * p.cloud_split.width() / cw);
                const int sj = std::min(p.cloud_split.height() - 1, j * p.cloud_split.height() / ch);
                const float cover = p.cloud_split.at(si, sj, 0), halo = p.cloud_split.at(si, sj, 1);
                const float keep = cover > 1e-6f ? std::clamp((cover - halo) / cover, 0.0f, 1.0f) : 1.0f;
                p.caster_cover.at(i, j, 0) *= keep;
            }
    }
}

Status plan_lighting(RelightPlan::Data& p, const RelightSettings& s, const ExecContext& ctx, StageTimings* timings) {
    const lighting::LightingSettings ls = lighting_at_scale(s.lighting, p.scale);
    p.lighting_shadows = ls.shadows;
    p.lighting_shafts = ls.shafts;
    p.lighting_volume = s.clouds.volume;
    p.lighting_coverage = s.clouds.coverage;
    if (!ls.shadows && !ls.shafts) return Status::ok();
    ScopedTimer tm(timings, "Plan: lighting (original sun)");
    p.geometry = lighting::reconstruct(p.scene->depth, p.scene->sky_alpha, p.camera, ctx);
    p.shaft_step = ls.shaft.scale > 0 ? ls.shaft.scale : std::max(1, 4 / p.scale);
    // The shafts' reach: past the farthest surface (terrain shadows end there), and through
    // the air under the clouds when they cast shadows.
    const CloudCasters casters(p, s);
    p.shaft_far_m = std::max(1000.0, 1.05 * p.geometry.far_m);
    if (!casters.list.empty()) p.shaft_far_m = std::max(p.shaft_far_m, 30000.0);
    const double R = p.sky->luts().model.bottom_radius;
    const bool own_sun = p.original_sun == "photo";
    const lighting::ShadowMap terrain = own_sun ? lighting::ShadowMap(p.geometry, p.sun0, ls.shadow, ctx) : lighting::ShadowMap();
    std::optional<lighting::CloudShadowMap> cloud_map;
    if (own_sun && !casters.list.empty())
        cloud_map.emplace(casters.list, p.sun0, cloud_fit_points(p), R, s.sky.altitude_m, ls.shadow, ctx);
    const lighting::CloudShadowMap* cm = cloud_map ? &*cloud_map : nullptr;
    // The original sun's shadows and shafts are divided out of the photo only when that sun is
    // the photo's own: a guessed or default sun's would be invented (a guessed sun behind the
    // camera put the photo's low clouds' shadows over the air in front, and dividing them out
    // brightened the sky twofold). Then every pixel keeps the global model at the original
    // sun (the disc's visible fraction) and the air its full in-scatter.
    const bool measured = p.original_sun == "photo";
    if (ls.shadows) {
        if (measured) {
            ImageF raw, tmp;
            sun_visibility(p, &terrain, cm, ctx, p.visibility0, raw, tmp);
        } else {
            p.visibility0 = ImageF(p.w, p.h, 1, float(p.vis0));
        }
    }
    if (ls.shafts) {
        p.shaft_keep0 = measured ? shaft_keep(p, p.sun0, &terrain, cm, ls.shaft, ctx.seed(), 0, ctx)
                                 : ImageF((p.w + p.shaft_step - 1) / p.shaft_step, (p.h + p.shaft_step - 1) / p.shaft_step, 3, 1.0f);
    }
    return Status::ok();
}

}  // namespace sunshift::render
