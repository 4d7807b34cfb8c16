// make_plan(): the scene-dependent part of relight() (see relight.cpp for the method).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/render.h>
#include <sunshift/core/color.h>
#include <sunshift/core/fast_math.h>
#include <sunshift/core/parallel.h>

#include "analysis/filters.h"
#include "render/plan.h"
#include "render/pyramid.h"

namespace sunshift::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using analysis::detail::parallel_ranges;
// Glare window: a smoothstep from kGlareIn to kGlareOut sun radii; the push-pull crop
// reaches kFillMargin radii from the sun.
constexpr double kGlareIn = 1.2, kGlareOut = 2.5, kFillMargin = 2.9;
// The halo "clouds" cleared around a moved sun: a Gaussian of this many sun radii.
constexpr double kHaloClear = 4.0;

double lum3(const std::array<double, 4>& m) { return 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2]; }

}  // namespace

void az_el(const glm::dvec3& d, double& az, double& el) {
    el = std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg;
    az = std::atan2(d.x, d.y) / kDeg;
}

double disc_visibility(const RelightPlan::Data& p, const glm::dvec3& sun, double el) {
    double px, py;
    const int w = p.w, h = p.h;
    if (!p.camera.project(sun, px, py) || px < 0 || py < 0 || px >= w || py >= h) return el > 0 ? 1.0 : 0.0;
    const ImageF& alpha = p.scene->sky_alpha;
    const ImageF& cloud = p.scene->cloud_mask;
    const double rad = std::max(2.0, p.disc_radius_px) + 1.0;
    double vis = 0.0, n = 0.0;
    for (int y = std::max(0, int(py - rad)); y <= std::min(h - 1, int(py + rad)); ++y)
        for (int x = std::max(0, int(px - rad)); x <= std::min(w - 1, int(px + rad)); ++x) {
            if (glm::dot(p.camera.direction(x + 0.5, y + 0.5), sun) < p.cos_disc) continue;
            vis += alpha.at(x, y, 0) * (1.0 - (cloud.empty() ? 0.0 : cloud.at(x, y, 0)));
            n += 1.0;
        }
    return n > 0 ? vis / n : (el > 0 ? 1.0 : 0.0);
}

glm::dvec3 ground_irradiance(const RelightPlan::Data& p, const glm::dvec3& sun, double vis) {
    atmosphere::Rgb e_sun, e_sky;
    p.sky->sun_and_sky_irradiance(p.camera_pos, glm::normalize(p.camera_pos), sun, e_sun, e_sky);
    return e_sun * vis + e_sky;
}

double direct_illuminance(const RelightPlan::Data& p, const glm::dvec3& sun) {
    atmosphere::Rgb e_sun, e_sky;
    p.sky->sun_and_sky_irradiance(p.camera_pos, glm::normalize(p.camera_pos), sun, e_sun, e_sky);
    return std::max(0.0, 0.2126 * e_sun.x + 0.7152 * e_sun.y + 0.0722 * e_sun.z);
}

void AerialGrid::sample(int x, int y, float depth_m, float out[3]) const {
    const float fx = std::min(float(x) / kStep, float(gw - 1)), fy = std::min(float(y) / kStep, float(gh - 1));
    const int x0 = std::min(int(fx), std::max(0, gw - 2)), y0 = std::min(int(fy), std::max(0, gh - 2));
    const int x1 = std::min(x0 + 1, gw - 1), y1 = std::min(y0 + 1, gh - 1);
    const float tx = fx - float(x0), ty = fy - float(y0);
    const float d = std::clamp(depth_m, float(kNear), float(kFar));
    const float fb = float(std::log(d / kNear) / std::log(kFar / kNear) * (kBins - 1));
    const int b0 = std::min(int(fb), kBins - 2);
    const float tb = fb - float(b0);
    for (int c = 0; c < 3; ++c) {
        const auto at = [&](int i, int j) {
            const float* v = values.pixel(i, j);
            return v[b0 * 3 + c] + tb * (v[(b0 + 1) * 3 + c] - v[b0 * 3 + c]);
        };
        const float top = at(x0, y0) + tx * (at(x1, y0) - at(x0, y0));
        const float bot = at(x0, y1) + tx * (at(x1, y1) - at(x0, y1));
        out[c] = top + ty * (bot - top);
    }
}

AerialGrid aerial_grid(const RelightPlan::Data& p, const glm::dvec3& sun, const ExecContext& ctx) {
    AerialGrid g;
    g.gw = (p.w + AerialGrid::kStep - 1) / AerialGrid::kStep + 1;
    g.gh = (p.h + AerialGrid::kStep - 1) / AerialGrid::kStep + 1;
    g.values = ImageF(g.gw, g.gh, AerialGrid::kBins * 3);
    parallel_tiles(Roi{0, 0, g.gw, g.gh}, ctx, [&](const Tile& t) {
        for (int j = t.roi.y0; j < t.roi.y1; ++j)
            for (int i = t.roi.x0; i < t.roi.x1; ++i) {
                const glm::dvec3 v = p.camera.direction(std::min<double>(p.w, i * AerialGrid::kStep),
                                                        std::min<double>(p.h, j * AerialGrid::kStep));
                float* o = g.values.pixel(i, j);
                for (int b = 0; b < AerialGrid::kBins; ++b) {
                    const double d = AerialGrid::kNear *
                                     std::pow(AerialGrid::kFar / AerialGrid::kNear, double(b) / (AerialGrid::kBins - 1));
                    atmosphere::Rgb tr;
                    const atmosphere::Rgb l = p.sky->sky_radiance_to_point(p.camera_pos, p.camera_pos + d * v, sun, &tr);
                    for (int c = 0; c < 3; ++c) o[b * 3 + c] = float(p.exposure * l[c]);
                }
            }
    });
    return g;
}

Status make_plan(const ImageF& photo, const analysis::Scene& sc, const atmosphere::Sky& sky,
                 const RelightSettings& s, const ExecContext& ctx, RelightPlan& plan, StageTimings* timings) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    const int w = photo.width(), h = photo.height();
    if (w != sc.width || h != sc.height)
        return Status::bad_input("the photo is " + std::to_string(w) + "x" + std::to_string(h) +
                                 ", the scene " + std::to_string(sc.width) + "x" + std::to_string(sc.height));
    if (photo.channels() != 3) return Status::bad_input("the photo must have 3 channels");
    auto d = std::make_shared<RelightPlan::Data>();
    RelightPlan::Data& p = *d;
    p.photo = &photo;
    p.scene = &sc;
    p.sky = &sky;
    p.altitude_m = s.altitude_m;
    p.default_elevation_deg = s.default_elevation_deg;
    p.default_azimuth_deg = s.default_azimuth_deg;
    p.sun_size = s.sun_size;
    p.aerial_requested = s.aerial_perspective;
    p.aerial_perspective = s.aerial_perspective && !sc.depth.empty();
    p.w = w;
    p.h = h;
    p.camera_settings.vfov_deg = sc.camera.vfov_deg;
    p.camera_settings.pitch_deg = sc.camera.pitch_deg;
    p.camera_settings.roll_deg = sc.camera.roll_deg;
    p.camera = PinholeCamera(p.camera_settings, w, h);
    const auto& model = sky.luts().model;
    p.camera_pos = glm::dvec3(0.0, 0.0, model.bottom_radius + std::max(s.altitude_m, 0.5));
    p.cos_disc = std::cos(model.sun_angular_radius * s.sun_size);
    p.disc_radius_px = 0.5 * h * model.sun_angular_radius * s.sun_size / std::tan(0.5 * p.camera_settings.vfov_deg * kDeg);

    // The original sun (camera frame: azimuth 0 = view direction, since yaw = 0).
    p.el0 = s.default_elevation_deg;
    p.az0 = s.default_azimuth_deg;
    if (sc.sun.present) az_el(p.camera.direction(sc.sun.x, sc.sun.y), p.az0, p.el0);
    p.sun0 = direction_from_az_el(p.az0, p.el0);

    constexpr int kSmall = RelightPlan::Data::kSmallFactor;
    {
        ScopedTimer tm(timings, "Plan: sky at the original sun");
        atmosphere::SkyRenderSettings rs;
        rs.width = (w + kSmall - 1) / kSmall;
        rs.height = (h + kSmall - 1) / kSmall;
        rs.projection = atmosphere::Projection::pinhole;
        rs.camera = p.camera_settings;
        rs.altitude_m = s.altitude_m;
        rs.sun_disk = false;
        rs.sun_elevation_deg = p.el0;
        rs.sun_azimuth_deg = p.az0;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(p.cr0, sky, rs, ctx));
    }
    {
        ScopedTimer tm(timings, "Plan: sky statistics");
        p.alpha_small = analysis::detail::downsample(sc.sky_alpha, kSmall, ctx);
        p.photo_sky = weighted_mean_rgb(photo, sc.sky_alpha, ctx);
        p.sky_weight = p.photo_sky[3];
        p.has_sky = p.sky_weight > 1e-3 * w * h;
        const auto r0_sky = weighted_mean_rgb(p.cr0, p.alpha_small, ctx);
        // Exposure of the renders in photo units (a sky-less photo: middle grey 0.18 for the sky).
        if (p.has_sky && lum3(r0_sky) > 0) {
            p.exposure = lum3(p.photo_sky) / lum3(r0_sky) * (r0_sky[3] / p.sky_weight);
        } else {
            const auto all = weighted_mean_rgb(p.cr0, ImageF(), ctx);
            p.exposure = 0.18 * all[3] / std::max(1e-9, lum3(all));  // all[3] = pixel count
        }
        for (float& v : p.cr0.data()) v *= float(p.exposure);
        // Colour transfer: the rendered-at-original sky's statistics onto the photo's.
        if (p.has_sky) {
            lab_statistics(p.cr0, p.alpha_small, ctx, p.transfer.src_mean, p.transfer.src_std);
            for (int i = 0; i < 3; ++i) {
                p.transfer.tgt_mean[i] = sc.stats.sky_lab_mean[std::size_t(i)];
                p.transfer.tgt_std[i] = sc.stats.sky_lab_std[std::size_t(i)];
            }
        }
    }
    {
        ScopedTimer tm(timings, "Plan: transfer grid");
        p.f0 = transfer_grid(p.cr0, p.transfer, w, h, ctx);
    }
    if (!sc.cloud_mask.empty()) {
        ScopedTimer tm(timings, "Plan: cloud split");
        // At 1/4 size (the blur is wide: 0.5 % of the height there is still >= 1 px at 800 px),
        // upsampled bilinearly.
        const ImageF small = analysis::detail::downsample(sc.cloud_mask, 4, ctx);
        p.cloud_split = analysis::detail::upsample(analysis::detail::gaussian_blur(small, 0.02 * h / 4.0, ctx), w, h, ctx);
    }
    {
        ScopedTimer tm(timings, "Plan: alpha pyramid");
        p.alpha_pyramid = gaussian_pyramid(sc.sky_alpha, blend_levels(w, h), ctx);
    }
    if (p.aerial_perspective) {
        ScopedTimer tm(timings, "Plan: aerial perspective");
        p.aerial0 = aerial_grid(p, p.sun0, ctx);
    }
    p.vis0 = disc_visibility(p, p.sun0, p.el0);
    p.irradiance0 = ground_irradiance(p, p.sun0, p.vis0);
    p.sun_power0 = p.vis0 * direct_illuminance(p, p.sun0);

    // The photo's sun and glare as a layer. Glare (the disc's clipped blob, the lens's rays
    // and halo) is not sky: a moved sun takes it along, and the sky it covered must be
    // restored. The glare-free sky B is the photo's sky around the glare filled inwards by
    // push-pull (Gortler et al. 1996) over a window that is 1 within 1.2 r of the sun and
    // falls smoothly to 0 at 2.5 r (r = the sun mask's radius, within 2-10 % of the frame
    // height), non-sky pixels counting as unknown too: B continues the surrounding halo's
    // colour and brightness, so the restored patch shows no edge. The glare is
    // G = max(0, photo - B) x window x alpha. Earlier estimates from the render (k f(Cr0),
    // matched on a ring) left a flat disc of the ring's colour inside the warm halo.
    // HYTA marks the bright halo as cloud; near the old sun the frame treats such "clouds"
    // as clear sky once the sun has moved (relight.cpp).
    if (sc.sun.present && p.has_sky) {
        ScopedTimer tm(timings, "Plan: glare layer");
        p.sun0_px = sc.sun.x;
        p.sun0_py = sc.sun.y;
        const double r = std::clamp(sc.sun.radius_px, 0.02 * h, 0.1 * h);
        const double r_in = kGlareIn * r, r_out = kGlareOut * r, margin = kFillMargin * r;
        const ImageF& alpha = sc.sky_alpha;
        const auto dist = [&](int x, int y) {
            const double dx = x + 0.5 - p.sun0_px, dy = y + 0.5 - p.sun0_py;
            return std::sqrt(dx * dx + dy * dy);
        };
        const auto window = [&](double dd) {
            const double u = std::clamp((r_out - dd) / (r_out - r_in), 0.0, 1.0);
            return float(u * u * (3.0 - 2.0 * u));
        };
        // B by push-pull on a crop reaching `margin` beyond the window.
        const int fx0 = std::max(0, int(p.sun0_px - margin)), fx1 = std::min(w, int(p.sun0_px + margin) + 1);
        const int fy0 = std::max(0, int(p.sun0_py - margin)), fy1 = std::min(h, int(p.sun0_py + margin) + 1);
        const int gx0 = std::max(0, int(p.sun0_px - r_out)), gx1 = std::min(w, int(p.sun0_px + r_out) + 1);
        const int gy0 = std::max(0, int(p.sun0_py - r_out)), gy1 = std::min(h, int(p.sun0_py + r_out) + 1);
        if (fx1 > fx0 && fy1 > fy0 && gx1 > gx0 && gy1 > gy0) {
            ImageF crop = ImageF::uninitialized(fx1 - fx0, fy1 - fy0, 3), hole(fx1 - fx0, fy1 - fy0, 1);
            parallel_ranges(fy1 - fy0, ctx, [&](int ya, int yb) {
                for (int y = fy0 + ya; y < fy0 + yb; ++y)
                    for (int x = fx0; x < fx1; ++x) {
                        for (int c = 0; c < 3; ++c) crop.at(x - fx0, y - fy0, c) = photo.at(x, y, c);
                        hole.at(x - fx0, y - fy0, 0) = std::max(window(dist(x, y)), 1.0f - alpha.at(x, y, 0));
                    }
            });
            const ImageF fill = push_pull_fill(crop, hole, ctx);
            p.glare.x0 = gx0;
            p.glare.y0 = gy0;
            p.glare.values = ImageF(gx1 - gx0, gy1 - gy0, 3, 0.0f);
            parallel_ranges(gy1 - gy0, ctx, [&](int ya, int yb) {
                for (int y = gy0 + ya; y < gy0 + yb; ++y)
                    for (int x = gx0; x < gx1; ++x) {
                        const float smooth = window(dist(x, y));
                        const float win = smooth * alpha.at(x, y, 0);
                        if (win <= 0.0f) continue;
                        const float* bk = fill.pixel(x - fx0, y - fy0);
                        float* o = p.glare.values.pixel(x - gx0, y - gy0);
                        for (int c = 0; c < 3; ++c) o[c] = win * std::max(0.0f, photo.at(x, y, c) - bk[c]);
                    }
            });
        }
        // Radial profile of the excess on sky pixels (alpha > 0.5), every other pixel each way.
        const int bins = std::clamp(int(r_out), 8, 1024);
        p.glare_bin_px = r_out / bins;
        p.glare_radius_px = r_out;
        p.sun_radius_px = r;
        std::vector<double> sum(std::size_t(bins) * 3, 0.0), cnt(std::size_t(bins), 0.0);
        for (int y = gy0; y < gy1; y += 2)
            for (int x = gx0; x < gx1; x += 2) {
                const double a = alpha.at(x, y, 0);
                if (a <= 0.5) continue;
                const double dd = dist(x, y);
                const int bin = int(dd / p.glare_bin_px);
                if (bin >= bins) continue;
                const float* g = p.glare.values.pixel(x - gx0, y - gy0);
                for (int c = 0; c < 3; ++c) sum[std::size_t(bin) * 3 + std::size_t(c)] += g[c] / a;
                cnt[std::size_t(bin)] += 1;
            }
        p.glare_profile.assign(std::size_t(bins) * 3, 0.0f);
        for (int c = 0; c < 3; ++c) {
            float prev = -1.0f;
            for (int b = 0; b < bins; ++b) {
                const std::size_t i = std::size_t(b) * 3 + std::size_t(c);
                float v = cnt[std::size_t(b)] > 0 ? float(sum[i] / cnt[std::size_t(b)]) : prev;
                if (v < 0.0f) v = 0.0f;                  // no sky yet from the centre out
                if (prev >= 0.0f) v = std::min(v, prev);  // non-increasing
                p.glare_profile[i] = v;
                prev = v;
            }
        }
        // A bin before the first sky pixel (the sun's centre behind the ridge) takes the
        // first measured value.
        for (int c = 0; c < 3; ++c) {
            int first = -1;
            for (int b = 0; b < bins && first < 0; ++b)
                if (cnt[std::size_t(b)] > 0) first = b;
            for (int b = 0; b < first; ++b)
                p.glare_profile[std::size_t(b) * 3 + std::size_t(c)] = p.glare_profile[std::size_t(first) * 3 + std::size_t(c)];
        }
        const glm::dvec3 centre = p.sun0;
        p.sun_disc_radiance0 = sky.sun_radiance(p.camera_pos, centre, p.sun0, 1.0);
    }
    if (!p.cloud_split.empty() && p.sun_radius_px > 0) {
        ScopedTimer tm(timings, "Plan: cloud halo");
        const double big_r = kHaloClear * p.sun_radius_px, inv2 = 1.0 / (big_r * big_r);
        p.cloud_halo = ImageF::uninitialized(w, h, 1);
        parallel_ranges(h, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x) {
                    const double dx = x + 0.5 - p.sun0_px, dy = y + 0.5 - p.sun0_py;
                    const double q = (dx * dx + dy * dy) * inv2;
                    p.cloud_halo.at(x, y, 0) = q < 9.0 ? float(p.cloud_split.at(x, y, 0) * std::exp(-q)) : 0.0f;
                }
        });
    }
    {
        ScopedTimer tm(timings, "Plan: photo log-average");
        // Every other pixel each way (as the frame's): sum of log2(1e-4 + L).
        struct Acc {
            double sum = 0, n = 0;
        };
        const Acc a = deterministic_reduce(
            photo.roi(), ctx, Acc{},
            [&](const Roi& r) {
                Acc q;
                for (int y = r.y0 + (r.y0 & 1); y < r.y1; y += 2)
                    for (int x = r.x0 + (r.x0 & 1); x < r.x1; x += 2) {
                        q.sum += fast_log2(1e-4f + luminance(photo.pixel(x, y)));  // as the frame's
                        q.n += 1;
                    }
                return q;
            },
            [](Acc x, const Acc& y) {
                x.sum += y.sum;
                x.n += y.n;
                return x;
            });
        p.log_photo = a.sum;
        p.log_samples = a.n;
    }
    plan = RelightPlan(std::move(d));
    return Status::ok();
}

}  // namespace sunshift::render
