// Pass clouds (paper 5.2, 7.2-7.3): the volumetric clouds (include/sunshift/clouds/) marched
// per sky pixel through the photo's camera, lit by the atmosphere at the new sun, and what
// becomes of the photo's clouds (settings.clouds.mode, render/settings.h):
//   keep   per pixel of the photo's soft cloud mask m >= kCloudMin, one march of the volume
//          at full coverage along the view ray (the pixel is cloud; how much of it is, the
//          mask says) lit for the original and the new sun at once; the light samples read
//          the photo's cloud cover where they project (plan cloud_light_cover: the mask
//          projected onto the cloud layer along the view rays), so a cloud shades its
//          neighbours as the photo has them. With the clear sky S_k behind the cloud:
//              C_k = L_k + T S_k,   ratio = (C_1 + e) / (C_0 + e),  e = 1e-4,
//          (S_k the 1/4-size renders of the sky_render pass and the plan, identical for an
//          unmoved sun, so the ratio is exactly 1 there and the photo comes back; L_k with
//          the aerial perspective between the camera and the cloud, CloudAerial). The sky
//          layer relights the photo's pixel by m ratio + (1 - m) R (R the clear sky's
//          ratio): the photo's soft cloud edge is part cloud, part sky. The structure stays
//          the photo's, the light (orange undersides, dark bases, a sun behind them) the
//          volume's. (A march at coverage m thinned the edges to clear sky, whose bluer
//          ratio then lit the photo's bright cloud edges as a blue-white fringe.)
//   paper  the same pixels rendered with coverage 1 (the paper sets C_w = 1 and masks with
//          the soft mask), C = L + T S_1, colour-transferred like the sky: t C + (1 - t) f(C).
//   add, procedural: rendered clouds of the painted mask (coverage along the view ray =
//          the mask at the pixel) or of the procedural coverage (the weather noise, per
//          sample), faded toward the horizon, over the sky layer: L + T x sky.
//   remove, procedural, paper: the sky layer fills the photo's clouds with the plan's
//          clear sky.
// The new sun's disc and the foreground's direct light are dimmed by the volume's
// transmittance toward the sun (the march of the view ray through the sun's pixel).
//   reads  plan: cloud_noise, cloud_light_cover, added_mask, added_light_cover, cr0, camera,
//          exposure; scene cloud_mask, sky_alpha; sun1, sun0, t, transfer1, buf.sky_small
//   writes buf.cloud_colour, buf.cloud_over, buf.cloud_depth (per pixel the transmittance of
//          all the clouds in front of the sky: 1 - the soft mask for the photo's clouds,
//          the volume's for rendered ones; and their opacity-weighted distance in metres, 0
//          without cloud: for the shadows and light shafts), the cloud_* flags,
//          sun_transmittance, vis1, vis_ratio
//   layers clouds (rendered cloud radiance), cloud_transmittance, cloud_depth (T, metres),
//          cloud_ratio (keep) or cloud_paper
#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

#include <sunshift/clouds/march.h>
#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>
#include <sunshift/core/rng.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"
#include "render/plan/lighting.h"

namespace sunshift::render::passes {
namespace {

constexpr int kSmall = RelightPlan::Data::kSmallFactor;

// The keep ratios of nodes whose old light the photo did not record, from the nodes around
// them (the caller says why):
// node (i, j) is marched at pixel (i k + k / 2, j k + k / 2); channel 3 marks marched nodes,
// channel 4 holds the luminance of their old radiance C_0.
void fill_unrecorded_ratios(const FrameState& f, int k, ImageF& nodes) {
    const ImageF& photo = *f.plan.photo;
    const int gw = nodes.width(), gh = nodes.height();
    ImageF ratio(gw, gh, 3, 0.0f), hole(gw, gh, 1, 1.0f);  // unmarked nodes: holes
    bool any = false;
    for (int j = 0; j < gh; ++j)
        for (int i = 0; i < gw; ++i) {
            const float* c3 = nodes.pixel(i, j);
            if (c3[3] <= 0.0f) continue;
            const float* ph = photo.pixel(std::min(f.w - 1, i * k + k / 2), std::min(f.h - 1, j * k + k / 2));
            // Unrecorded peak: the volume's old radiance over 0.8 to 1.6 times the photo's.
            const float l0 = c3[4], lv = luminance(ph);
            const float u = std::clamp((l0 / std::max(lv, 1e-4f) - 0.8f) / 0.8f, 0.0f, 1.0f);
            // Or clipped (plan.h clip_weight): the photo could not record a peak there at all.
            const float clip = f.plan.display_referred ? clip_weight(std::max({ph[0], ph[1], ph[2]})) : 0.0f;
            const float w = std::max(u * u * (3.0f - 2.0f * u), clip) * near_photo_sun(f.plan, i * k + k / 2 + 0.5, j * k + k / 2 + 0.5);
            std::copy(c3, c3 + 3, ratio.pixel(i, j));
            hole.at(i, j, 0) = w;
            any |= w > 0.0f;
        }
    if (!any) return;
    const ImageF fill = imaging::push_pull_fill(ratio, hole, f.ctx);
    const float mv = float(f.moved);
    for (int j = 0; j < gh; ++j)
        for (int i = 0; i < gw; ++i) {
            float* c3 = nodes.pixel(i, j);
            const float w = mv * hole.at(i, j, 0);
            if (c3[3] <= 0.0f || w <= 0.0f) continue;
            for (int c = 0; c < 3; ++c) c3[c] += w * (fill.at(i, j, c) - c3[c]);
        }
}

// Bilinear lookup of a 1/4-size render at frame pixel (x, y), the same weights for every
// render (so equal renders give equal values).
void quarter_sample(const ImageF& q, int x, int y, float out[3]) {
    const float fx = std::clamp((float(x) + 0.5f) / float(kSmall) - 0.5f, 0.0f, float(q.width() - 1));
    const float fy = std::clamp((float(y) + 0.5f) / float(kSmall) - 0.5f, 0.0f, float(q.height() - 1));
    const int x0 = std::min(int(fx), std::max(0, q.width() - 2)), y0 = std::min(int(fy), std::max(0, q.height() - 2));
    const int x1 = std::min(x0 + 1, q.width() - 1), y1 = std::min(y0 + 1, q.height() - 1);
    const float tx = fx - float(x0), ty = fy - float(y0);
    for (int c = 0; c < 3; ++c) {
        const float a = q.at(x0, y0, c) + tx * (q.at(x1, y0, c) - q.at(x0, y0, c));
        const float b = q.at(x0, y1, c) + tx * (q.at(x1, y1, c) - q.at(x0, y1, c));
        out[c] = a + ty * (b - a);
    }
}

// Aerial perspective between the camera and the clouds: for a cloud at distance d along a
// view ray the pixel is T_air(d) L + (1 - T_c) A(d) + T_c S, A(d) the atmosphere's
// in-scattered radiance over the first d metres (blocked behind the cloud in proportion to
// its opacity 1 - T_c), T_air(d) the air's transmittance (Sky::sky_radiance_to_point).
// Tabulated per frame on image nodes every kStep pixels x kBins distances log-spaced over
// [kNear, kFar]: haze is smooth in direction, so each pixel interpolates (bilinear, then in
// log distance). A per sun, T_air shared.
struct CloudAerial {
    static constexpr int kStep = 64, kBins = 10;
    static constexpr double kNear = 500.0, kFar = 150000.0;
    int gw = 0, gh = 0, suns = 0;
    ImageF values;  // gw x gh x (kBins x (3 T + 3 A per sun))

    CloudAerial(const RelightPlan::Data& p, const glm::dvec3* sun, int n_suns, const ExecContext& ctx) : suns(n_suns) {
        gw = (p.w + kStep - 1) / kStep + 1;
        gh = (p.h + kStep - 1) / kStep + 1;
        const int per_bin = 3 + 3 * suns;
        values = ImageF(gw, gh, kBins * per_bin);
        parallel_tiles(Roi{0, 0, gw, gh}, ctx, [&](const Tile& t) {
            for (int j = t.roi.y0; j < t.roi.y1; ++j)
                for (int i = t.roi.x0; i < t.roi.x1; ++i) {
                    glm::dvec3 v = p.camera.direction(std::min<double>(p.w, i * kStep), std::min<double>(p.h, j * kStep));
                    // Rays below the horizon: the cloud layer is met just above it.
                    if (v.z < 0.01) v = glm::normalize(glm::dvec3(v.x, v.y, 0.0) * (1.0 / std::max(1e-9, std::hypot(v.x, v.y))) +
                                                       glm::dvec3(0.0, 0.0, 0.01));
                    float* o = values.pixel(i, j);
                    for (int b = 0; b < kBins; ++b) {
                        const double d = kNear * std::pow(kFar / kNear, double(b) / (kBins - 1));
                        for (int k = 0; k < suns; ++k) {
                            atmosphere::Rgb tr;
                            const atmosphere::Rgb l = p.sky->sky_radiance_to_point(p.camera_pos, p.camera_pos + d * v, sun[k], &tr);
                            for (int c = 0; c < 3; ++c) {
                                if (k == 0) o[b * per_bin + c] = float(tr[c]);
                                o[b * per_bin + 3 + 3 * k + c] = float(p.exposure * l[c]);
                            }
                        }
                    }
                }
        });
    }

    /// At pixel (x, y), distance d: T_air (3) and A for each sun (3 each).
    void sample(int x, int y, float depth_m, float* t_air, float* a) const {
        float v[9];
        const int per_bin = 3 + 3 * suns;
        sample_log_distance_grid(values, kStep, kNear, kFar, kBins, per_bin, x, y, depth_m, v);
        std::copy(v, v + 3, t_air);
        std::copy(v + 3, v + per_bin, a);
    }
};

class CloudsPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Clouds",
                                "5.2, 7.2-7.3 (volumetric clouds after Schneider 2015; keep: beyond the paper)",
                                {{"plan.cloud_noise", Varies::photo},
                                 {"plan.cloud_light_cover", Varies::photo},
                                 {"plan.added_mask", Varies::photo},
                                 {"scene.cloud_mask", Varies::photo},
                                 {"plan.cr0", Varies::photo},
                                 {"sun1", Varies::sun},
                                 {"buf.sky_small", Varies::sun},
                                 {"t", Varies::sun},
                                 {"transfer1", Varies::sun},
                                 {"settings.clouds", Varies::settings}},
                                {"buf.cloud_colour", "buf.cloud_over", "buf.cloud_depth", "sun_transmittance", "vis1",
                                 "vis_ratio"},
                                {"clouds", "cloud_transmittance", "cloud_ratio", "cloud_depth"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        const std::string& mode = p.clouds_mode;
        if (mode == "off") return Status::ok();
        const CloudSettings& cs = f.settings.clouds;
        const analysis::Scene& sc = *p.scene;
        const double R = p.sky->luts().model.bottom_radius;
        // A reduced-resolution frame (the preview) of rendered clouds takes half the view steps
        // (its pixels are 2-4 times wider, so are the features a step can resolve) and one ray
        // per 2 x 2 pixels; keep's ratio is cheap there already and keeps its steps (halved,
        // the quarter preview of palm island fell from 27 to 26 dB PSNR against the full frame).
        const bool rendered = mode != "keep";
        clouds::CloudVolumeSettings vs = cs.volume;
        if (f.scale() > 1 && rendered) {
            vs.steps = std::max(16, vs.steps / 2);
            vs.steps_horizon = std::max(vs.steps, vs.steps_horizon / 2);
        }
        const clouds::CloudVolume vol(*p.cloud_noise, vs, R, f.settings.sky.altitude_m);
        std::optional<ScopedTimer> tables(std::in_place, f.timings, "light tables");
        const clouds::CloudLight light1(*p.sky, cs.volume, f.sun1, p.exposure, f.ctx);
        const bool has_mask = !sc.cloud_mask.empty() && !p.cloud_light_cover.empty();
        f.cloud_keep = (mode == "keep" || mode == "add") && has_mask;
        f.cloud_paper = mode == "paper" && has_mask;
        f.cloud_over = mode == "add" || mode == "procedural";
        f.cloud_fill = (mode == "remove" || mode == "procedural" || mode == "paper") && !p.clear_fill.empty();
        std::optional<clouds::CloudLight> light0;
        if (f.cloud_keep) light0.emplace(*p.sky, cs.volume, p.sun0, p.exposure, f.ctx);
        // Aerial perspective: for keep the original and the new sun, else the new one.
        const glm::dvec3 aerial_suns[2] = {f.cloud_keep ? p.sun0 : f.sun1, f.sun1};
        const CloudAerial aerial(p, aerial_suns, f.cloud_keep ? 2 : 1, f.ctx);
        tables.reset();
        ScopedTimer marching(f.timings, "march");

        std::optional<clouds::CoverageField> photo_cover, added_cover;
        const clouds::CoverageField full_cover(1.0f);
        if (has_mask) photo_cover.emplace(p.cloud_light_cover, p.camera_settings, f.w, f.h);
        const bool painted = !p.added_mask.empty();
        if (f.cloud_over) {
            if (mode == "add" && painted)
                added_cover.emplace(p.added_light_cover, p.camera_settings, f.w, f.h);
            else
                added_cover.emplace(*p.cloud_noise, cs.volume, cs.coverage);
        }

        clouds::MarchInput keep_in, paper_in, over_in;
        // The photo's clouds are lit in a structureless slab (plan slab_noise), without detail.
        clouds::CloudVolumeSettings slab_settings = vs;
        slab_settings.detail_distance_m = 0;
        std::optional<clouds::CloudVolume> slab;
        if (p.slab_noise) slab.emplace(*p.slab_noise, slab_settings, R, f.settings.sky.altitude_m);
        paper_in.volume = over_in.volume = &vol;
        keep_in.volume = slab ? &*slab : &vol;
        if (f.cloud_keep) {
            keep_in.lights[0] = &*light0;
            keep_in.lights[1] = &light1;
            keep_in.suns = 2;
            keep_in.light_coverage = &*photo_cover;
            keep_in.fade = false;
        }
        paper_in.lights[0] = &light1;
        paper_in.light_coverage = &full_cover;
        paper_in.fade = false;
        over_in.lights[0] = &light1;
        over_in.light_coverage = added_cover ? &*added_cover : nullptr;
        over_in.fade = true;

        if (f.cloud_keep || f.cloud_paper) imaging::ensure_size(f.buf.cloud_colour, f.w, f.h, 3);
        if (f.cloud_over) imaging::ensure_size(f.buf.cloud_over, f.w, f.h, 4);
        const LabTransfer& tf = f.transfer1;
        const float t = float(f.t);
        const std::uint64_t seed = f.ctx.seed();
        const ImageF& alpha = sc.sky_alpha;
        const int k = cs.march_scale > 0 ? cs.march_scale : (!rendered || f.scale() > 1 ? 2 : 1);
        const int gw = (f.w + k - 1) / k, gh = (f.h + k - 1) / k;
        // What a pixel needs marched.
        auto wants = [&](int x, int y, bool& keep, bool& paper, bool& over) {
            const float m = has_mask ? sc.cloud_mask.at(x, y, 0) : 0.0f;
            const float sun = sc.sun_mask.empty() ? 0.0f : sc.sun_mask.at(x, y, 0);
            keep = f.cloud_keep && FrameState::keep_marches(m, sun);
            paper = f.cloud_paper && paper_share(f.plan, m, sun) >= FrameState::kCloudMin;
            over = f.cloud_over && alpha.at(x, y, 0) > 0.02f && (!painted || p.added_mask.at(x, y, 0) >= FrameState::kCloudMin);
        };
        // One view ray through image point (px, py) (pixel (x, y) holds it): keep's ratio or
        // paper's colour into c3 (3 floats), the added clouds' radiance and transmittance into
        // o4 (4 floats). Returns the density samples taken.
        auto shade = [&](double px, double py, int x, int y, bool keep, bool paper, bool over, float* c3, float* o4,
                         float* td, std::int64_t& n_rays, float* l0 = nullptr) {
            td[0] = 1.0f;
            td[1] = 0.0f;
            const glm::dvec3 d = p.camera.direction(px, py);
            const double dir[3] = {d.x, d.y, d.z};
            const float jitter = rng_for(seed, StageId::clouds, x, y, std::uint32_t(k), cs.frame).uniform();
            clouds::MarchResult r;
            std::int64_t n = 0;
            float s1[3];
            if (keep || paper) quarter_sample(f.buf.sky_small, x, y, s1);
            float t_air[3], a[6];
            if (keep) {
                clouds::march(keep_in, dir, 1.0f, jitter, r);
                float s0[3];
                quarter_sample(p.cr0, x, y, s0);
                aerial.sample(x, y, r.depth_m, t_air, a);
                const float o = 1.0f - r.transmittance;
                float c0[3], c1[3];
                for (int c = 0; c < 3; ++c) {
                    c0[c] = t_air[c] * r.radiance[0][c] + o * a[c] + r.transmittance * s0[c];
                    c1[c] = t_air[c] * r.radiance[1][c] + o * a[3 + c] + r.transmittance * s1[c];
                }
                for (int c = 0; c < 3; ++c) c3[c] = (c1[c] + 1e-4f) / (c0[c] + 1e-4f);
                if (l0) *l0 = luminance(c0);
                // The photo says how opaque its cloud is (the mask), the volume how far.
                td[0] = 1.0f - (has_mask ? sc.cloud_mask.at(x, y, 0) : 0.0f);
                td[1] = r.depth_m;
                ++n_rays;
                n += r.samples;
            } else if (paper) {
                clouds::march(paper_in, dir, 1.0f, jitter, r);
                aerial.sample(x, y, r.depth_m, t_air, a);
                float cc[3], fc[3];
                for (int c = 0; c < 3; ++c)
                    cc[c] = t_air[c] * r.radiance[0][c] + (1.0f - r.transmittance) * a[c] + r.transmittance * s1[c];
                tf.apply(cc, fc);
                for (int c = 0; c < 3; ++c) c3[c] = t * cc[c] + (1.0f - t) * fc[c];
                td[0] = 1.0f - paper_share(p, sc.cloud_mask.at(x, y, 0), sc.sun_mask.empty() ? 0.0f : sc.sun_mask.at(x, y, 0)) *
                                   (1.0f - r.transmittance);
                td[1] = r.depth_m;
                ++n_rays;
                n += r.samples;
            }
            if (over) {
                clouds::march(over_in, dir, painted ? p.added_mask.at(x, y, 0) : -1.0f, jitter, r);
                aerial.sample(x, y, r.depth_m, t_air, a);
                const float* a1 = f.cloud_keep ? a + 3 : a;
                for (int c = 0; c < 3; ++c) o4[c] = t_air[c] * r.radiance[0][c] + (1.0f - r.transmittance) * a1[c];
                o4[3] = r.transmittance;
                if (td[1] <= 0.0f) td[1] = r.depth_m;  // the nearer layer: the photo's cloud, when there is one
                td[0] *= r.transmittance;
                ++n_rays;
                n += r.samples;
            }
            return n;
        };
        std::atomic<std::int64_t> rays{0}, samples{0};
        // Nodes: every k-th pixel's block, marched through the block's centre when any of its
        // pixels needs it (k = 1: every pixel). Channel 3 of `colour`, 4 of `over` mark the
        // marched nodes.
        ImageF node_colour(gw, gh, 5, 0.0f), node_over(gw, gh, 5, 0.0f), node_td(gw, gh, 3, 0.0f);
        imaging::ensure_size(f.buf.cloud_depth, f.w, f.h, 2);
        parallel_tiles(Roi{0, 0, gw, gh}, f.ctx, [&](const Tile& tile) {
            std::int64_t n_rays = 0, n_samples = 0;
            for (int j = tile.roi.y0; j < tile.roi.y1; ++j)
                for (int i = tile.roi.x0; i < tile.roi.x1; ++i) {
                    bool keep = false, paper = false, over = false;
                    for (int y = j * k; y < std::min(f.h, (j + 1) * k); ++y)
                        for (int x = i * k; x < std::min(f.w, (i + 1) * k); ++x) {
                            bool a, b, c;
                            wants(x, y, a, b, c);
                            keep |= a;
                            paper |= b;
                            over |= c;
                        }
                    if (!keep && !paper && !over) continue;
                    const int x = std::min(f.w - 1, i * k + k / 2), y = std::min(f.h - 1, j * k + k / 2);
                    const double px = std::min(double(f.w), (i + 0.5) * k), py = std::min(double(f.h), (j + 0.5) * k);
                    float* c3 = node_colour.pixel(i, j);
                    float* o4 = node_over.pixel(i, j);
                    float* td = node_td.pixel(i, j);
                    n_samples += shade(px, py, x, y, keep, paper, over, c3, o4, td, n_rays, c3 + 4);
                    td[2] = 1.0f;
                    c3[3] = (keep || paper) ? 1.0f : 0.0f;
                    o4[4] = over ? 1.0f : 0.0f;
                }
            rays += n_rays;
            samples += n_samples;
        });
        // Where the photo did not record the old light the volume predicts, its ratio
        // C_1 / C_0 does not apply: toward the photo's sun the volume's forward peak (C_0
        // 40-50 times the photo's clipped white on the shared bright-cloud mountain lake, far
        // above the glow of the hazy city square's sun) turned the glow into a near-black hole
        // once the sun moved. Keep nodes near the photo's sun (plan.h near_photo_sun) whose
        // C_0 is over 0.8 to 1.6 times the photo's luminance (elsewhere the volume is 0.5-0.65
        // times the photo; nodes just short of 1.1 at the edge of the peak fed the fill a
        // ratio half too low, a dark disc in the hazy city square) take the ratio of the
        // cloud around them (push-pull over the node grid), in proportion to the move, so
        // that an unmoved sun still gives exactly 1.
        // Not over the whole frame: a sunset's dark bases, which the volume lights more
        // than the photo shows, lost their relit shading.
        if (f.cloud_keep && f.moved > 0.0) fill_unrecorded_ratios(f, k, node_colour);
        // Pixels from the nodes: bilinear over the marched nodes around (node (i, j) sits at
        // pixel ((i + 1/2) k - 1/2, ...)), each weighted down by how much the pixel's guide
        // differs from the node's (the cloud mask for keep and paper, the sky alpha for the
        // added clouds: the depth-aware upsample of the preview, so a cloud's ratio does not
        // bleed across its edge); a pixel with no marched node around is marched itself.
        parallel_tiles(Roi{0, 0, f.w, f.h}, f.ctx, [&](const Tile& tile) {
            std::int64_t n_rays = 0, n_samples = 0;
            for (int y = tile.roi.y0; y < tile.roi.y1; ++y)
                for (int x = tile.roi.x0; x < tile.roi.x1; ++x) {
                    bool keep = false, paper = false, over = false;
                    wants(x, y, keep, paper, over);
                    float* oc = (keep || paper) ? f.buf.cloud_colour.pixel(x, y) : nullptr;
                    float* oo = f.cloud_over ? f.buf.cloud_over.pixel(x, y) : nullptr;
                    if (oo) {
                        oo[0] = oo[1] = oo[2] = 0.0f;
                        oo[3] = 1.0f;
                    }
                    float* od = f.buf.cloud_depth.pixel(x, y);
                    od[0] = 1.0f;
                    od[1] = 0.0f;
                    if (!keep && !paper && !over) continue;
                    if (k == 1) {
                        const float* c3 = node_colour.pixel(x, y);
                        const float* o4 = node_over.pixel(x, y);
                        const float* td = node_td.pixel(x, y);
                        if (oc) std::copy(c3, c3 + 3, oc);
                        if (over) std::copy(o4, o4 + 4, oo);
                        od[0] = td[0];
                        od[1] = td[1];
                        continue;
                    }
                    const float fx = (float(x) + 0.5f) / float(k) - 0.5f, fy = (float(y) + 0.5f) / float(k) - 0.5f;
                    const int i0 = std::clamp(int(std::floor(fx)), 0, gw - 1), j0 = std::clamp(int(std::floor(fy)), 0, gh - 1);
                    const int i1 = std::min(i0 + 1, gw - 1), j1 = std::min(j0 + 1, gh - 1);
                    const float tx = std::clamp(fx - float(i0), 0.0f, 1.0f), ty = std::clamp(fy - float(j0), 0.0f, 1.0f);
                    const float m_px = has_mask ? sc.cloud_mask.at(x, y, 0) : 0.0f, a_px = alpha.at(x, y, 0);
                    float acc_c[3] = {0, 0, 0}, acc_o[4] = {0, 0, 0, 0}, acc_t[2] = {0, 0}, wc = 0, wo = 0, wt = 0;
                    const int ni[4] = {i0, i1, i0, i1}, nj[4] = {j0, j0, j1, j1};
                    const float nw[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
                    for (int q = 0; q < 4; ++q) {
                        const int cx = std::min(f.w - 1, ni[q] * k + k / 2), cy = std::min(f.h - 1, nj[q] * k + k / 2);
                        const float* c3 = node_colour.pixel(ni[q], nj[q]);
                        const float* o4 = node_over.pixel(ni[q], nj[q]);
                        const float* td = node_td.pixel(ni[q], nj[q]);
                        if (td[2] > 0.0f) {
                            acc_t[0] += nw[q] * td[0];
                            acc_t[1] += nw[q] * td[1];
                            wt += nw[q];
                        }
                        if ((keep || paper) && c3[3] > 0.0f) {
                            const float dm = (has_mask ? sc.cloud_mask.at(cx, cy, 0) : 0.0f) - m_px;
                            const float wq = nw[q] / (1.0f + 100.0f * dm * dm) + 1e-6f;
                            for (int c = 0; c < 3; ++c) acc_c[c] += wq * c3[c];
                            wc += wq;
                        }
                        if (over && o4[4] > 0.0f) {
                            const float da = alpha.at(cx, cy, 0) - a_px;
                            const float wq = nw[q] / (1.0f + 100.0f * da * da) + 1e-6f;
                            for (int c = 0; c < 4; ++c) acc_o[c] += wq * o4[c];
                            wo += wq;
                        }
                    }
                    if (((keep || paper) && wc <= 0.0f) || (over && wo <= 0.0f)) {
                        float c3[3] = {0, 0, 0}, o4[4] = {0, 0, 0, 1}, td[2];
                        n_samples += shade(x + 0.5, y + 0.5, x, y, keep && wc <= 0.0f, paper && wc <= 0.0f, over && wo <= 0.0f,
                                           c3, o4, td, n_rays);
                        if (wt <= 0.0f) {
                            acc_t[0] = td[0];
                            acc_t[1] = td[1];
                            wt = 1.0f;
                        }
                        if ((keep || paper) && wc <= 0.0f) {
                            std::copy(c3, c3 + 3, acc_c);
                            wc = 1.0f;
                        }
                        if (over && wo <= 0.0f) {
                            std::copy(o4, o4 + 4, acc_o);
                            wo = 1.0f;
                        }
                    }
                    if (oc)
                        for (int c = 0; c < 3; ++c) oc[c] = acc_c[c] / wc;
                    if (over)
                        for (int c = 0; c < 4; ++c) oo[c] = acc_o[c] / wo;
                    if (wt > 0.0f) {
                        od[0] = acc_t[0] / wt;
                        od[1] = acc_t[1] / wt;
                    }
                }
            rays += n_rays;
            samples += n_samples;
        });
        if (f.keep_aovs()) {
            ImageF layer(f.w, f.h, 3, 0.0f), layer_t(f.w, f.h, 1, 1.0f);
            if (f.cloud_over)
                for (int y = 0; y < f.h; ++y)
                    for (int x = 0; x < f.w; ++x) {
                        const float* o = f.buf.cloud_over.pixel(x, y);
                        for (int c = 0; c < 3; ++c) layer.at(x, y, c) = o[c];
                        layer_t.at(x, y, 0) = o[3];
                    }
            f.publish("clouds", std::move(layer));
            f.publish("cloud_transmittance", std::move(layer_t));
        }
        f.frame.cloud_rays = rays.load();
        f.frame.cloud_samples = samples.load();

        // The sun behind the clouds: the transmittance of its own view ray.
        f.sun_transmittance = sun_transmittance(f, vol, light1, photo_cover, added_cover);
        f.frame.sun_transmittance = f.sun_transmittance;
        if (f.angle_deg >= 1e-9) {
            f.vis1 = disc_visibility_alpha(p, f.sun1, f.el1) * f.sun_transmittance;
            f.vis_ratio = p.vis0 > 0 ? std::clamp(f.vis1 / p.vis0, 0.0, 1.0) : (f.vis1 > 0 ? 1.0 : 0.0);
            f.frame.sun_visible = f.vis1;
        }
        if (f.keep_aovs()) f.publish("cloud_depth", f.buf.cloud_depth);
        if (f.keep_aovs() && (f.cloud_keep || f.cloud_paper)) {
            // Only the pixels the pass wrote: elsewhere the buffer holds an older frame's values
            // (the frame never reads them; the layer would mislead).
            ImageF layer = f.buf.cloud_colour;
            for (int y = 0; y < f.h; ++y)
                for (int x = 0; x < f.w; ++x) {
                    bool keep = false, paper = false, over = false;
                    wants(x, y, keep, paper, over);
                    if (!keep && !paper) std::fill_n(layer.pixel(x, y), layer.channels(), 0.0f);
                }
            f.publish(f.cloud_keep ? "cloud_ratio" : "cloud_paper", std::move(layer));
        }
        return Status::ok();
    }

private:
    // Coverage along the sun's view ray: the photo's mask at the sun's pixel less the photo
    // sun's halo part (keep, add, paper; none off the frame: there the sun counts as clear, as
    // disc_visibility has it),
    // the painted mask there or the procedural field (add, procedural); remove: no clouds.
    static double sun_transmittance(const FrameState& f, const clouds::CloudVolume& vol, const clouds::CloudLight& light,
                                    const std::optional<clouds::CoverageField>& photo_cover,
                                    const std::optional<clouds::CoverageField>& added_cover) {
        const RelightPlan::Data& p = f.plan;
        const std::string& mode = p.clouds_mode;
        if (mode == "remove" || f.el1 < -1.0) return 1.0;
        double px = -1, py = -1;
        const bool inside = p.camera.project(f.sun1, px, py) && px >= 0 && py >= 0 && px < f.w && py < f.h;
        const int x = inside ? int(px) : 0, y = inside ? int(py) : 0;
        const double dir[3] = {f.sun1.x, f.sun1.y, f.sun1.z};
        const float jitter = 0.5f;
        double T = 1.0;
        clouds::MarchInput in;
        in.volume = &vol;
        in.lights[0] = &light;
        clouds::MarchResult r;
        const analysis::Scene& sc = *p.scene;
        if ((f.cloud_keep || f.cloud_paper) && inside) {
            // The photo sun's halo, which HYTA calls cloud, does not hide the moved sun (the
            // sky layer counts it as clear sky once the sun moves; the shadows leave it out).
            const float m = sc.cloud_mask.at(x, y, 0) * halo_free(p, x, y);
            if (m >= FrameState::kCloudMin) {
                std::optional<clouds::CoverageField> casters;
                if (!p.caster_cover.empty()) casters.emplace(p.caster_cover, p.camera_settings, f.w, f.h);
                in.light_coverage = casters ? &*casters : &*photo_cover;
                in.fade = false;
                clouds::march(in, dir, f.cloud_paper ? 1.0f : m, jitter, r);
                T *= r.transmittance;
            }
        }
        if (f.cloud_over && added_cover) {
            const bool painted = !p.added_mask.empty();
            if (!painted || inside) {
                const float c = painted ? p.added_mask.at(x, y, 0) : -1.0f;
                if (!painted || c >= FrameState::kCloudMin) {
                    in.light_coverage = &*added_cover;
                    in.fade = true;
                    clouds::march(in, dir, c, jitter, r);
                    T *= r.transmittance;
                }
            }
        }
        return T;
    }
};

}  // namespace

const Pass& clouds() {
    static const CloudsPass k;
    return k;
}

}  // namespace sunshift::render::passes
