// relight(): frame assembly for a new sun (see include/sunshift/render/relight.h).
//
// Units. The atmosphere renders absolute radiance; the photo is display-referred linear
// light of unknown exposure. The rendered skies are brought to the photo's units by one
// factor e = mean photo sky luminance / mean rendered sky luminance at the ORIGINAL sun, so
// brightness changes between the original and the new sun carry through.
//
// Sky (6.1, with one change). f is Reinhard's lαβ transfer taking the rendered sky at the
// original sun onto the photo sky's statistics. The paper's sky is P = t Cr + (1 - t) f(Cr)
// (Cr rendered for the new sun). To keep the photo's own sky (its clouds, texture, camera
// colour) where the sun has not moved far, we blend with the photo's sky relit by the ratio
// of the transferred renders, Cs f(Cr_new) / f(Cr_orig):
//     C's = (1 - t) Cs f(Cr_new) / f(Cr_orig) + t P,   t = 1 - exp(-(angle / scale)^2),
// so t = 0 (sun unmoved) returns the photo's sky exactly and t -> 1 the paper's. Cloud
// pixels (soft mask c) keep the relit photo clouds whatever t (no cloud renderer yet).
// The photo's sun pixels (and glare) are filled from the surrounding relit sky by push-pull
// once the sun has moved (over 1 degree), and the new sun disc (rendered, limb-darkened,
// behind clouds) is added after the blend.
//
// Foreground (6.2). Q = mean(Cf) / mean(Cs), mean(C'f) = Q mean(C's), C'f = Cf mean(C'f) /
// mean(Cf) (eq. 13): a per-channel gain mean(C's) / mean(Cs), whose luminance we replace by
// the ratio of the horizontal sun + sky illuminance (new / original sun), which falls
// monotonically as the sun sets, keeping eq. 13's colour (--foreground-gain sky). By default
// (irradiance) the colour comes from the irradiance ratio per channel as well: eq. 13's
// colour follows the VISIBLE sky, which turns white toward the sun and blue away from it,
// so a sideways move of the sun recoloured the ground by up to 6 % on the shared photos. Hunt effect (eq. 14):
// C''f = (C'f / L'f)^s L'f with s = (visible fraction ratio) x (direct solar illuminance on
// the ground, new / original, at most 1)^(1/4): the paper's "normalised cosine-weighted
// power of the visible sun", softened by the 4th root because the plain ratio already greys
// a golden-hour scene (sun at 10 degrees: ratio 0.2), which real golden hours are not.
//
// Blend (6.3): Laplacian pyramids of C's and C''f, weighted by the soft sky alpha's Gaussian
// pyramid, in the compressed domain x / (1 + x) (an HDR sky would leak into the ground). Tone mapping: Reinhard 2002 with key scale k = (log-average of the photo / of the
// frame)^adaptation (a camera partly re-exposing; 1 is Reinhard's own normalisation) and
// white point max(1, k x 99.9th percentile luminance off the sun disc): white 1 and k 1 are
// the identity on [0, 1], so an unmoved sun gives back the input.
#include <sunshift/render/relight.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/render.h>
#include <sunshift/core/camera.h>
#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

#include "analysis/filters.h"

namespace sunshift::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void az_el(const glm::dvec3& d, double& az, double& el) {
    el = std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg;
    az = std::atan2(d.x, d.y) / kDeg;
}

}  // namespace

std::array<double, 4> weighted_mean_rgb(const ImageF& rgb, const ImageF& w, const ExecContext& ctx) {
    using S = std::array<double, 4>;
    return deterministic_reduce(
        rgb.roi(), ctx, S{},
        [&](const Roi& r) {
            S p{};
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x) {
                    const double a = w.empty() ? 1.0 : w.at(x, y, 0);
                    const float* c = rgb.pixel(x, y);
                    p[0] += a * c[0];
                    p[1] += a * c[1];
                    p[2] += a * c[2];
                    p[3] += a;
                }
            return p;
        },
        [](S a, const S& b) {
            for (int i = 0; i < 4; ++i) a[std::size_t(i)] += b[std::size_t(i)];
            return a;
        });
}

namespace {

double luminance_of(const atmosphere::Rgb& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// Direct solar illuminance on a horizontal ground (lux-like, luminance of the irradiance).
double sun_power(const atmosphere::Sky& sky, const glm::dvec3& camera, const glm::dvec3& sun) {
    atmosphere::Rgb e_sun, e_sky;
    sky.sun_and_sky_irradiance(camera, glm::normalize(camera), sun, e_sun, e_sky);
    return std::max(0.0, 0.2126 * e_sun.x + 0.7152 * e_sun.y + 0.0722 * e_sun.z);
}

}  // namespace

Status validate(const RelightSettings& s) {
    if (!(s.sun_size > 0 && s.sun_size <= 50)) return Status::invalid_argument("--sun-size must be in (0, 50]");
    if (!(s.transfer_scale_deg > 0 && s.transfer_scale_deg <= 180))
        return Status::invalid_argument("--transfer-scale must be in (0, 180] degrees");
    if (!(s.altitude_m >= 0 && s.altitude_m <= 1e5)) return Status::invalid_argument("altitude must be in [0, 1e5] m");
    if (s.placement == SunPlacement::angles && !(s.elevation_deg >= -90 && s.elevation_deg <= 90))
        return Status::invalid_argument("--sun-elevation must be in [-90, 90]");
    if (s.foreground_gain != "irradiance" && s.foreground_gain != "sky")
        return Status::invalid_argument("--foreground-gain must be irradiance or sky");
    if (!(s.adaptation >= 0.0 && s.adaptation <= 1.0)) return Status::invalid_argument("--adaptation must be in [0, 1]");
    if (s.tonemap != "reinhard" && s.tonemap != "none")
        return Status::invalid_argument("--tonemap must be reinhard or none");
    if (!std::isfinite(s.exposure_ev) || std::fabs(s.exposure_ev) > 30)
        return Status::invalid_argument("--exposure must be within +-30 EV");
    if (!std::isfinite(s.sun_x) || !std::isfinite(s.sun_y)) return Status::invalid_argument("--sun-to must be finite");
    return Status::ok();
}

Status relight(const ImageF& photo, const analysis::Scene& sc, const atmosphere::Sky& sky,
               const RelightSettings& s, const ExecContext& ctx, Frame& frame, StageTimings* timings) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    const int w = photo.width(), h = photo.height();
    if (w != sc.width || h != sc.height)
        return Status::bad_input("the photo is " + std::to_string(w) + "x" + std::to_string(h) +
                                 ", the scene " + std::to_string(sc.width) + "x" + std::to_string(sc.height));
    frame = Frame{};
    CameraSettings cs;
    cs.vfov_deg = sc.camera.vfov_deg;
    cs.pitch_deg = sc.camera.pitch_deg;
    cs.roll_deg = sc.camera.roll_deg;
    const PinholeCamera cam(cs, w, h);

    // Sun directions (camera frame: azimuth 0 = view direction, since yaw = 0).
    double el0 = s.default_elevation_deg, az0 = s.default_azimuth_deg;
    if (sc.sun.present) az_el(cam.direction(sc.sun.x, sc.sun.y), az0, el0);
    double el1 = el0, az1 = az0;
    switch (s.placement) {
        case SunPlacement::original: break;
        case SunPlacement::pixel: az_el(cam.direction(s.sun_x, s.sun_y), az1, el1); break;
        case SunPlacement::angles: el1 = s.elevation_deg; az1 = s.azimuth_deg; break;
        case SunPlacement::delta: el1 = std::clamp(el0 + s.elevation_deg, -90.0, 90.0); az1 = az0 + s.azimuth_deg; break;
    }
    const glm::dvec3 sun0 = direction_from_az_el(az0, el0), sun1 = direction_from_az_el(az1, el1);
    const double angle = std::acos(std::clamp(glm::dot(sun0, sun1), -1.0, 1.0)) / kDeg;
    const double t = s.transfer ? 1.0 - std::exp(-std::pow(angle / s.transfer_scale_deg, 2.0)) : 1.0;
    const double moved = std::clamp(angle / 1.0, 0.0, 1.0);  // 0 unmoved .. 1 beyond 1 degree
    frame.transfer_t = t;
    frame.sun_elevation_deg = el1;
    frame.sun_azimuth_deg = az1;

    // Skies at the original and the new sun, through the photo's camera.
    atmosphere::SkyRenderSettings rs;
    rs.width = w;
    rs.height = h;
    rs.projection = atmosphere::Projection::pinhole;
    rs.camera = cs;
    rs.altitude_m = s.altitude_m;
    rs.sun_disk = false;
    // The new sky at full size (it is seen), and both skies at 1/4 size: the renders are
    // smooth, and the exposure factor, the transfer statistics and the transfer ratio only
    // need them coarsely. Both small skies are made the same way, so an unmoved sun gives a
    // ratio of exactly 1.
    constexpr int kSmall = 4;
    ImageF cr0, cr1, cr1_small;
    atmosphere::SkyRenderSettings rs_small = rs;
    rs_small.width = (w + kSmall - 1) / kSmall;
    rs_small.height = (h + kSmall - 1) / kSmall;
    {
        ScopedTimer tm(timings, "Sky (original + new sun)");
        rs_small.sun_elevation_deg = el0;
        rs_small.sun_azimuth_deg = az0;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr0, sky, rs_small, ctx));
        rs_small.sun_elevation_deg = el1;
        rs_small.sun_azimuth_deg = az1;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr1_small, sky, rs_small, ctx));
        rs.sun_elevation_deg = el1;
        rs.sun_azimuth_deg = az1;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr1, sky, rs, ctx));
    }
    const ImageF& alpha = sc.sky_alpha;
    const ImageF alpha_small = analysis::detail::downsample(alpha, kSmall, ctx);
    double sky_weight = 0.0;
    std::array<double, 4> photo_sky{}, r0_sky{};
    {
        ScopedTimer tm(timings, "Sky means");
        photo_sky = weighted_mean_rgb(photo, alpha, ctx);
        r0_sky = weighted_mean_rgb(cr0, alpha_small, ctx);
        sky_weight = photo_sky[3];
    }
    const bool has_sky = sky_weight > 1e-3 * w * h;
    const auto lum3 = [](const std::array<double, 4>& m) { return 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2]; };
    // Exposure of the renders in photo units (a sky-less photo: middle grey 0.18 for the sky).
    double e = 0.0;
    if (has_sky && lum3(r0_sky) > 0) e = lum3(photo_sky) / lum3(r0_sky) * (r0_sky[3] / sky_weight);
    else {
        const auto all = weighted_mean_rgb(cr0, ImageF(), ctx);
        e = 0.18 * all[3] / std::max(1e-9, lum3(all));  // all[3] = pixel count: mean = sum / n
    }
    for (ImageF* img : {&cr0, &cr1, &cr1_small})
        for (float& v : img->data()) v *= float(e);

    // Colour transfer: rendered-at-original sky statistics onto the photo's.
    LabTransfer f;
    {
        ScopedTimer tm(timings, "Colour transfer stats");
        if (has_sky) {
            lab_statistics(cr0, alpha_small, ctx, f.src_mean, f.src_std);
            for (int i = 0; i < 3; ++i) {
                f.tgt_mean[i] = sc.stats.sky_lab_mean[std::size_t(i)];
                f.tgt_std[i] = sc.stats.sky_lab_std[std::size_t(i)];
            }
        } else {
            for (int i = 0; i < 3; ++i) f.tgt_std[i] = f.src_std[i] = 1.0;
        }
    }

    // Visible fraction of a sun disc: measured on the sky alpha and the cloud mask where the
    // disc falls in the frame; outside it the sun is taken as unoccluded above the horizon.
    // The same rule for the original and the new sun, so an unmoved sun changes nothing.
    const double cos_disc = std::cos(sky.luts().model.sun_angular_radius * s.sun_size);
    const auto visible = [&](const glm::dvec3& sun_dir, double el) {
        double px, py;
        if (!cam.project(sun_dir, px, py) || px < 0 || py < 0 || px >= w || py >= h) return el > 0 ? 1.0 : 0.0;
        double vis = 0.0, n = 0.0;
        const double rad = std::max(2.0, 0.5 * h * sky.luts().model.sun_angular_radius * s.sun_size /
                                             std::tan(0.5 * cs.vfov_deg * kDeg)) + 1.0;
        for (int y = std::max(0, int(py - rad)); y <= std::min(h - 1, int(py + rad)); ++y)
            for (int x = std::max(0, int(px - rad)); x <= std::min(w - 1, int(px + rad)); ++x) {
                if (glm::dot(cam.direction(x + 0.5, y + 0.5), sun_dir) < cos_disc) continue;
                const double cloud = sc.cloud_mask.empty() ? 0.0 : sc.cloud_mask.at(x, y, 0);
                vis += alpha.at(x, y, 0) * (1.0 - cloud);
                n += 1.0;
            }
        return n > 0 ? vis / n : (el > 0 ? 1.0 : 0.0);
    };
    const double vis0 = visible(sun0, el0), vis1 = angle < 1e-9 ? vis0 : visible(sun1, el1);
    frame.sun_visible = vis1;

    // The new sun disc (limb-darkened, size scale), in photo units.
    ImageF sun_layer(w, h, 3, 0.0f);
    const glm::dvec3 camera_pos(0.0, 0.0, sky.luts().model.bottom_radius + std::max(s.altitude_m, 0.5));
    {
        ScopedTimer tm(timings, "Sun disc");
        // Only the disc's bounding box when its centre projects into (or near) the frame;
        // a disc whose centre is off-frame by more than its radius is not drawn.
        double px = 0, py = 0;
        const bool in_view = cam.project(sun1, px, py);
        const double rad = 0.5 * h * sky.luts().model.sun_angular_radius * s.sun_size /
                               std::tan(0.5 * cs.vfov_deg * kDeg) + 2.0;
        const int bx0 = in_view ? std::max(0, int(px - rad)) : 0, bx1 = in_view ? std::min(w, int(px + rad) + 1) : 0;
        const int by0 = in_view ? std::max(0, int(py - rad)) : 0, by1 = in_view ? std::min(h, int(py + rad) + 1) : 0;
        for (int y = by0; y < by1; ++y)
            for (int x = bx0; x < bx1; ++x) {
                const glm::dvec3 v = cam.direction(x + 0.5, y + 0.5);
                if (glm::dot(v, sun1) < cos_disc) continue;
                const atmosphere::Rgb l = sky.sun_radiance(camera_pos, v, sun1, s.sun_size);
                const double cloud = sc.cloud_mask.empty() ? 0.0 : sc.cloud_mask.at(x, y, 0);
                float* p = sun_layer.pixel(x, y);
                p[0] = float(e * l.x * (1.0 - cloud));
                p[1] = float(e * l.y * (1.0 - cloud));
                p[2] = float(e * l.z * (1.0 - cloud));
            }
    }

    // The transfer f of both renders on a grid of every 4th pixel (the renders are smooth:
    // the disc is a separate layer), bilinear in between: f costs 3 logs and 3 powers.
    struct Coarse {
        int step = 4, gw = 0, gh = 0;
        ImageF f0, f1;
        void sample(int x, int y, float a[3], float b[3]) const {
            const float fx = std::min(float(x) / step, float(gw - 1)), fy = std::min(float(y) / step, float(gh - 1));
            const int x0 = std::min(int(fx), std::max(0, gw - 2)), y0 = std::min(int(fy), std::max(0, gh - 2));
            const int x1 = std::min(x0 + 1, gw - 1), y1 = std::min(y0 + 1, gh - 1);
            const float tx = fx - x0, ty = fy - y0;
            for (int c = 0; c < 3; ++c) {
                const auto lerp2 = [&](const ImageF& m) {
                    const float top = m.at(x0, y0, c) + tx * (m.at(x1, y0, c) - m.at(x0, y0, c));
                    const float bot = m.at(x0, y1, c) + tx * (m.at(x1, y1, c) - m.at(x0, y1, c));
                    return top + ty * (bot - top);
                };
                a[c] = lerp2(f0);
                b[c] = lerp2(f1);
            }
        }
    } coarse;
    {
        ScopedTimer tm(timings, "Colour transfer grid");
        coarse.gw = (w + coarse.step - 1) / coarse.step + 1;
        coarse.gh = (h + coarse.step - 1) / coarse.step + 1;
        coarse.f0 = ImageF(coarse.gw, coarse.gh, 3);
        coarse.f1 = ImageF(coarse.gw, coarse.gh, 3);
        // Grid node (i, j) sits at pixel (i * step, j * step) of the frame, i.e. at
        // ((i * step + 0.5) / 4 - 0.5, ...) of the 1/4-size skies (bilinear there).
        const auto fetch = [&](const ImageF& img, double fx, double fy, float out[3]) {
            fx = std::clamp(fx, 0.0, double(img.width() - 1));
            fy = std::clamp(fy, 0.0, double(img.height() - 1));
            const int x0 = std::min(int(fx), std::max(0, img.width() - 2)), y0 = std::min(int(fy), std::max(0, img.height() - 2));
            const int x1 = std::min(x0 + 1, img.width() - 1), y1 = std::min(y0 + 1, img.height() - 1);
            const float tx = float(fx - x0), ty = float(fy - y0);
            for (int c = 0; c < 3; ++c) {
                const float top = img.at(x0, y0, c) + tx * (img.at(x1, y0, c) - img.at(x0, y0, c));
                const float bot = img.at(x0, y1, c) + tx * (img.at(x1, y1, c) - img.at(x0, y1, c));
                out[c] = top + ty * (bot - top);
            }
        };
        parallel_tiles(Roi{0, 0, coarse.gw, coarse.gh}, ctx, [&](const Tile& tile) {
            for (int j = tile.roi.y0; j < tile.roi.y1; ++j)
                for (int i = tile.roi.x0; i < tile.roi.x1; ++i) {
                    const double px = (std::min(w - 1, i * coarse.step) + 0.5) / kSmall - 0.5;
                    const double py = (std::min(h - 1, j * coarse.step) + 0.5) / kSmall - 0.5;
                    float c0[3], c1[3];
                    fetch(cr0, px, py, c0);
                    fetch(cr1_small, px, py, c1);
                    f.apply(c0, coarse.f0.pixel(i, j));
                    f.apply(c1, coarse.f1.pixel(i, j));
                }
        });
    }
    // Where the photo's sun was: its mask widened over the glare (a Gaussian of 0.6 sun
    // radii, x 2.5, capped at 1), replaced by the rendered sky once the sun has moved.
    ImageF sun_replace;
    if (!sc.sun_mask.empty() && sc.sun.present && moved > 0.0) {
        sun_replace = analysis::detail::gaussian_blur(sc.sun_mask, std::max(2.0, 0.6 * sc.sun.radius_px), ctx);
        // (values under 1e-3 are dropped: the box-cascade Gaussian has long flat tails)
        for (float& v : sun_replace.data()) {
            v = std::min(1.0f, 2.5f * v) * float(moved);
            if (v < 1e-3f) v = 0.0f;
        }
    }
    // Sky layer.
    ImageF sky_out(w, h, 3);
    {
        ScopedTimer tm(timings, "Sky composite");
        parallel_tiles(photo.roi(), ctx, [&](const Tile& tile) {
            for (int y = tile.roi.y0; y < tile.roi.y1; ++y)
                for (int x = tile.roi.x0; x < tile.roi.x1; ++x) {
                    const float* cs_px = photo.pixel(x, y);
                    float f0[3], f1[3];
                    coarse.sample(x, y, f0, f1);
                    const float* r1 = cr1.pixel(x, y);
                    const float cloud = sc.cloud_mask.empty() ? 0.0f : sc.cloud_mask.at(x, y, 0);
                    float* o = sky_out.pixel(x, y);
                    for (int c = 0; c < 3; ++c) {
                        const float ratio = (f1[c] + 1e-4f) / (f0[c] + 1e-4f);
                        const float relit = cs_px[c] * ratio;
                        const float paper = float(t) * r1[c] + float(1.0 - t) * f1[c];
                        o[c] = cloud * relit + (1.0f - cloud) * (float(1.0 - t) * relit + float(t) * paper);
                    }
                }
        });
    }

    // The photo's sun and glare: filled from the surrounding relit sky (push-pull), so the
    // hole takes the colour around it; a rendered patch there showed as a disc of another
    // colour, worst for large glare masks and for false suns.
    if (!sun_replace.empty()) {
        ScopedTimer tm(timings, "Sun removal");
        // Only around the hole: its bounding box grown by a quarter of its size on every side.
        int bx0 = w, by0 = h, bx1 = -1, by1 = -1;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (sun_replace.at(x, y, 0) > 1e-3f) {
                    bx0 = std::min(bx0, x);
                    bx1 = std::max(bx1, x);
                    by0 = std::min(by0, y);
                    by1 = std::max(by1, y);
                }
        if (bx1 >= 0) {
            const int gx = bx1 - bx0 + 1, gy = by1 - by0 + 1, g = std::max(gx, gy) / 4 + 8;
            const int cx0 = std::max(0, bx0 - g), cy0 = std::max(0, by0 - g);
            const int cx1 = std::min(w, bx1 + 1 + g), cy1 = std::min(h, by1 + 1 + g);
            ImageF crop(cx1 - cx0, cy1 - cy0, 3), hole(cx1 - cx0, cy1 - cy0, 1);
            for (int y = cy0; y < cy1; ++y)
                for (int x = cx0; x < cx1; ++x) {
                    hole.at(x - cx0, y - cy0, 0) = sun_replace.at(x, y, 0);
                    for (int c = 0; c < 3; ++c) crop.at(x - cx0, y - cy0, c) = sky_out.at(x, y, c);
                }
            const ImageF fill = push_pull_fill(crop, hole, ctx);
            for (int y = cy0; y < cy1; ++y)
                for (int x = cx0; x < cx1; ++x) {
                    const float m = sun_replace.at(x, y, 0);
                    if (m <= 0.0f) continue;
                    float* o = sky_out.pixel(x, y);
                    for (int c = 0; c < 3; ++c) o[c] = (1.0f - m) * o[c] + m * fill.at(x - cx0, y - cy0, c);
                }
        }
    }

    // Foreground (eq. 13, 14).
    ImageF fg(w, h, 3);
    {
        ScopedTimer tm(timings, "Foreground recolour");
        std::array<double, 3> gain{1.0, 1.0, 1.0};
        if (has_sky) {
            // Mean of the new sky without the added disc (the sun would dominate the mean).
            const auto ms = weighted_mean_rgb(sky_out, alpha, ctx);
            for (int c = 0; c < 3; ++c)
                gain[std::size_t(c)] = photo_sky[std::size_t(c)] > 0 ? ms[std::size_t(c)] / photo_sky[std::size_t(c)] : 1.0;
        } else {
            const auto m0 = weighted_mean_rgb(cr0, ImageF(), ctx), m1 = weighted_mean_rgb(cr1_small, ImageF(), ctx);
            for (int c = 0; c < 3; ++c)
                gain[std::size_t(c)] = m0[std::size_t(c)] > 0 ? m1[std::size_t(c)] / m0[std::size_t(c)] : 1.0;
        }
        // Beyond eq. 13: its gain follows the mean of the VISIBLE sky, which brightens when
        // the sun nears the view direction even as it sets. The light on the ground is the
        // sun and sky irradiance of a horizontal surface, which falls monotonically with the
        // sun: it sets the gain's luminance; eq. 13 keeps setting its colour.
        {
            const auto irradiance = [&](const glm::dvec3& sun, double vis) {
                atmosphere::Rgb e_sun, e_sky;
                sky.sun_and_sky_irradiance(camera_pos, glm::normalize(camera_pos), sun, e_sun, e_sky);
                return e_sun * vis + e_sky;
            };
            const atmosphere::Rgb e0 = irradiance(sun0, vis0), e1 = irradiance(sun1, vis1);
            const double y_ratio = luminance_of(e0) > 0 ? luminance_of(e1) / luminance_of(e0) : 1.0;
            if (s.foreground_gain == "irradiance") {
                // Colour from the irradiance too: independent of where the camera looks.
                for (int c = 0; c < 3; ++c) gain[std::size_t(c)] = e0[c] > 0 ? e1[c] / e0[c] : y_ratio;
            } else {
                const double gy = 0.2126 * gain[0] + 0.7152 * gain[1] + 0.0722 * gain[2];
                for (double& g : gain) g = gy > 0 ? g / gy * y_ratio : y_ratio;
            }
        }
        const double p0 = vis0 * sun_power(sky, camera_pos, sun0), p1 = vis1 * sun_power(sky, camera_pos, sun1);
        // s = (visibility ratio) x (direct illuminance ratio)^(1/4): an occluded or set sun
        // greys the scene; a low but visible one (golden hour) only a little.
        const double vis_ratio = vis0 > 0 ? std::clamp(vis1 / vis0, 0.0, 1.0) : (vis1 > 0 ? 1.0 : 0.0);
        const double e_ratio = p0 > 0 ? std::clamp((p1 / std::max(vis1, 1e-12)) / (p0 / vis0), 0.0, 1.0) : 1.0;
        const double hs = s.hunt ? (vis1 > 0 ? vis_ratio * std::pow(e_ratio, 0.25) : 0.0) : 1.0;
        frame.hunt_s = hs;
        const float hsf = float(hs);
        parallel_tiles(photo.roi(), ctx, [&](const Tile& tile) {
            for (int y = tile.roi.y0; y < tile.roi.y1; ++y)
                for (int x = tile.roi.x0; x < tile.roi.x1; ++x) {
                    const float* p = photo.pixel(x, y);
                    float* o = fg.pixel(x, y);
                    for (int c = 0; c < 3; ++c) o[c] = float(p[c] * gain[std::size_t(c)]);
                    const float l = luminance(o);
                    if (hs < 1.0 && l > 0.0f)
                        for (int c = 0; c < 3; ++c)
                            o[c] = std::pow(std::max(o[c] / l, 0.0f), hsf) * l;
                }
        });
    }

    {
        ScopedTimer tm(timings, "Laplacian blend");
        // Blend in a compressed domain c = x / (1 + x) (undone after): near a low sun the sky
        // is tens of times brighter than the ground, and linear pyramid bands carry that
        // into the foreground as a bright fog around every skyline.
        const auto compress = [&](ImageF& img) {
            analysis::detail::parallel_ranges(img.height(), ctx, [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y) {
                    float* p = img.row(y);
                    for (int i = 0; i < img.width() * img.channels(); ++i) {
                        const float v = std::max(p[i], 0.0f);
                        p[i] = v / (1.0f + v);
                    }
                }
            });
        };
        ImageF sky_c = sky_out, fg_c = fg;
        compress(sky_c);
        compress(fg_c);
        frame.hdr = laplacian_blend(sky_c, fg_c, alpha, ctx);
        analysis::detail::parallel_ranges(h, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* p = frame.hdr.row(y);
                for (int i = 0; i < w * 3; ++i) {
                    const float c = std::clamp(p[i], 0.0f, 0.999999f);
                    p[i] = c / (1.0f - c);
                }
            }
        });
        // The sun disc after the blend: its radiance is 10^5-10^6 times the sky's, and the
        // pyramid's band-limited weights would ring around it. Behind the foreground by the
        // sky alpha; behind clouds (already in the layer); only once the sun has moved (an
        // unmoved sun is the photo's own).
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float* sp = sun_layer.pixel(x, y);
                if (sp[0] == 0.0f && sp[1] == 0.0f && sp[2] == 0.0f) continue;
                const float a = alpha.at(x, y, 0) * float(moved);
                float* p = frame.hdr.pixel(x, y);
                for (int c = 0; c < 3; ++c) p[c] += a * sp[c];
            }
    }
    {
        ScopedTimer tm(timings, "Tone map");
        // Exposure on the HDR frame; the display frame starts as its non-negative copy.
        const float gain = float(std::exp2(s.exposure_ev));
        frame.image = ImageF(w, h, 3);
        analysis::detail::parallel_ranges(h, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* p = frame.hdr.row(y);
                float* o = frame.image.row(y);
                for (int i = 0; i < 3 * w; ++i) {
                    p[i] *= gain;
                    o[i] = std::max(p[i], 0.0f);
                }
            }
        });
        if (s.tonemap == "reinhard") {
            // White point: 99.9th percentile of luminance off the sun disc, at least 1
            // (histogram of 4096 log-spaced bins over [1e-4, 1e4]; deterministic).
            // One deterministic reduction gives the histogram and both log-averages.
            struct Acc {
                std::vector<double> hist;
                double n = 0, log_frame = 0, log_photo = 0, samples = 0;
            };
            const Acc acc0 = deterministic_reduce(
                photo.roi(), ctx, Acc{std::vector<double>(4096, 0.0)},
                [&](const Roi& r) {
                    Acc a{std::vector<double>(4096, 0.0)};
                    // Every other pixel in each direction: a log-average and a percentile
                    // need no more, and the logs dominated the tone map.
                    for (int y = r.y0 + (r.y0 & 1); y < r.y1; y += 2)
                        for (int x = r.x0 + (r.x0 & 1); x < r.x1; x += 2) {
                            const double l = luminance(frame.image.pixel(x, y));
                            a.log_frame += std::log(1e-4 + l);
                            a.samples += 1;
                            a.log_photo += std::log(1e-4 + luminance(photo.pixel(x, y)));
                            if (sun_layer.at(x, y, 0) > 0.0f) continue;
                            const int b = std::clamp(int((std::log10(std::max(l, 1e-4)) + 4.0) / 8.0 * 4095.0), 0, 4095);
                            a.hist[std::size_t(b)] += 1;
                            a.n += 1;
                        }
                    return a;
                },
                [](Acc a, const Acc& b) {
                    for (std::size_t i = 0; i < a.hist.size(); ++i) a.hist[i] += b.hist[i];
                    a.n += b.n;
                    a.log_frame += b.log_frame;
                    a.log_photo += b.log_photo;
                    a.samples += b.samples;
                    return a;
                });
            const std::vector<double>& hist = acc0.hist;
            const double n = acc0.n;
            double cum = 0.0, white = 1.0;
            for (int b = 0; b < 4096; ++b) {
                cum += hist[std::size_t(b)];
                if (cum >= 0.999 * n) {
                    white = std::pow(10.0, (b + 1) / 4095.0 * 8.0 - 4.0);
                    break;
                }
            }
            // Camera adaptation: a camera re-exposes a brighter or darker scene partly. The key
            // scale k = (Lavg_photo / Lavg_frame)^adaptation (log-averages; 0 = none, 1 =
            // Reinhard's full normalisation). An unmoved sun has k = 1.
            const double k = std::pow(std::exp((acc0.log_photo - acc0.log_frame) / std::max(1.0, acc0.samples)), s.adaptation);
            frame.key_scale = k;
            white = std::max(1.0, white * k);
            tonemap_reinhard(frame.image, k, white, ctx);
        }
        analysis::detail::parallel_ranges(h, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* o = frame.image.row(y);
                for (int i = 0; i < 3 * w; ++i) o[i] = std::min(o[i], 1.0f);
            }
        });
    }
    if (s.keep_aovs) {
        frame.aovs["sky_render_original"] = analysis::detail::upsample(cr0, w, h, ctx);
        frame.aovs["sky_render"] = std::move(cr1);
        frame.aovs["sky"] = std::move(sky_out);
        frame.aovs["foreground"] = std::move(fg);
        frame.aovs["sun"] = std::move(sun_layer);
        frame.aovs["sky_alpha"] = sc.sky_alpha;
        frame.aovs["cloud_mask"] = sc.cloud_mask;
    }
    return Status::ok();
}

}  // namespace sunshift::render
