// make_plan(): the scene-dependent part of relight() (see relight.cpp for the method).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/render.h>
#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

#include "analysis/filters.h"
#include "render/plan.h"
#include "render/pyramid.h"

namespace sunshift::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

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
    {
        ScopedTimer tm(timings, "Plan: alpha pyramid");
        p.alpha_pyramid = gaussian_pyramid(sc.sky_alpha, pyramid_levels(w, h), ctx);
    }
    p.vis0 = disc_visibility(p, p.sun0, p.el0);
    p.irradiance0 = ground_irradiance(p, p.sun0, p.vis0);
    p.sun_power0 = p.vis0 * direct_illuminance(p, p.sun0);

    // The photo's sun and glare: its mask widened by a Gaussian of 0.6 sun radii, x 2.5,
    // capped at 1, kept on its bounding box grown by a quarter of its size (values under 1e-3
    // dropped: the box-cascade Gaussian has long flat tails).
    if (!sc.sun_mask.empty() && sc.sun.present) {
        ScopedTimer tm(timings, "Plan: sun hole");
        // The blur on a crop of the mask: its box grown by 4 box radii (+ 2), beyond which
        // the three box passes of gaussian_blur see only zeros, so the crop's blur is the
        // whole image's.
        const ImageF& mask = sc.sun_mask;
        int mx0 = w, my0 = h, mx1 = -1, my1 = -1;
        for (int y = 0; y < h; ++y) {
            const float* r = mask.row(y);
            for (int x = 0; x < w; ++x)
                if (r[x] > 0.0f) {
                    mx0 = std::min(mx0, x);
                    mx1 = std::max(mx1, x);
                    my0 = std::min(my0, y);
                    my1 = std::max(my1, y);
                }
        }
        if (mx1 >= 0) {
            const double sigma = std::max(2.0, 0.6 * sc.sun.radius_px);
            const int r = std::max(1, int(std::lround((std::sqrt(4.0 * sigma * sigma + 1.0) - 1.0) / 2.0)));
            const int m = 4 * r + 2;
            const int ox0 = std::max(0, mx0 - m), oy0 = std::max(0, my0 - m);
            const int ox1 = std::min(w, mx1 + 1 + m), oy1 = std::min(h, my1 + 1 + m);
            ImageF crop(ox1 - ox0, oy1 - oy0, 1);
            for (int y = oy0; y < oy1; ++y)
                for (int x = ox0; x < ox1; ++x) crop.at(x - ox0, y - oy0, 0) = mask.at(x, y, 0);
            const ImageF blur = analysis::detail::gaussian_blur(crop, sigma, ctx);
            const auto weight = [&](int x, int y) { return std::min(1.0f, 2.5f * blur.at(x - ox0, y - oy0, 0)); };
            int bx0 = w, by0 = h, bx1 = -1, by1 = -1;
            for (int y = oy0; y < oy1; ++y)
                for (int x = ox0; x < ox1; ++x)
                    if (weight(x, y) >= 1e-3f) {
                        bx0 = std::min(bx0, x);
                        bx1 = std::max(bx1, x);
                        by0 = std::min(by0, y);
                        by1 = std::max(by1, y);
                    }
            if (bx1 >= 0) {
                // Kept on the weights' box grown by a quarter of its size on every side (the
                // push-pull fill needs known sky around the hole).
                const int g = std::max(bx1 - bx0 + 1, by1 - by0 + 1) / 4 + 8;
                const int cx0 = std::max(0, bx0 - g), cy0 = std::max(0, by0 - g);
                const int cx1 = std::min(w, bx1 + 1 + g), cy1 = std::min(h, by1 + 1 + g);
                p.sun_hole.x0 = cx0;
                p.sun_hole.y0 = cy0;
                p.sun_hole.values = ImageF(cx1 - cx0, cy1 - cy0, 1);
                for (int y = cy0; y < cy1; ++y)
                    for (int x = cx0; x < cx1; ++x) {
                        const bool in = x >= ox0 && x < ox1 && y >= oy0 && y < oy1;
                        const float v = in ? weight(x, y) : 0.0f;
                        p.sun_hole.values.at(x - cx0, y - cy0, 0) = v < 1e-3f ? 0.0f : v;
                    }
            }
        }
    }
    {
        ScopedTimer tm(timings, "Plan: photo log-average");
        // Every other pixel each way (as the frame's): sum of log(1e-4 + L).
        struct Acc {
            double sum = 0, n = 0;
        };
        const Acc a = deterministic_reduce(
            photo.roi(), ctx, Acc{},
            [&](const Roi& r) {
                Acc q;
                for (int y = r.y0 + (r.y0 & 1); y < r.y1; y += 2)
                    for (int x = r.x0 + (r.x0 & 1); x < r.x1; x += 2) {
                        q.sum += std::log(1e-4 + double(luminance(photo.pixel(x, y))));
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
