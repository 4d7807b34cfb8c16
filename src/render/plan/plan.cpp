// make_plan(): the scene-dependent part of relight() (see relight.cpp for the method).
#include "render/plan/plan.h"
#include "render/plan/lighting.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/render.h>
#include <sunshift/core/color.h>
#include <sunshift/core/fast_math.h>
#include <sunshift/core/parallel.h>
#include <sunshift/core/quadratic_fit.h>

#include "imaging/filters.h"
#include "imaging/pyramid.h"

namespace sunshift::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using imaging::blend_levels;
using imaging::gaussian_pyramid;
using imaging::parallel_ranges;
using imaging::push_pull_fill;
// Glare layer, in sun radii: the background is fitted from kHaloFit out to kHaloOut, the
// halo profile tapers to 0 from kHaloTaper to kHaloOut.
constexpr double kHaloFit = 4.0, kHaloOut = 8.0, kHaloTaper = 6.0;
// The halo "clouds" cleared around a moved sun: beyond a core, a Gaussian of this many sun
// radii.
constexpr double kHaloClear = 4.0;

double lum3(const std::array<double, 4>& m) { return 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2]; }

}  // namespace

float foreground_hole(float alpha) { return std::clamp((alpha - 0.02f) / 0.28f, 0.0f, 1.0f); }

ImageF cloud_cover(const ImageF& cloud_mask, const ImageF& sky_alpha, const ImageF& sun_mask, double sigma_px,
                   const ExecContext& ctx) {
    // 4 x 4 box means of cloud x (1 - sun) and alpha x (1 - sun): the sun's own pixels say
    // nothing of the cloud cover there.
    const int w = cloud_mask.width(), h = cloud_mask.height(), qw = (w + 3) / 4, qh = (h + 3) / 4;
    ImageF small = ImageF::uninitialized(qw, qh, 1), small_alpha = ImageF::uninitialized(qw, qh, 1);
    parallel_ranges(qh, ctx, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < qw; ++i) {
                double c = 0.0, a = 0.0, n = 0.0;
                for (int y = 4 * j; y < std::min(h, 4 * j + 4); ++y)
                    for (int x = 4 * i; x < std::min(w, 4 * i + 4); ++x) {
                        const double k = sun_mask.empty() ? 1.0 : 1.0 - std::clamp(double(sun_mask.at(x, y, 0)), 0.0, 1.0);
                        c += k * cloud_mask.at(x, y, 0);
                        a += k * sky_alpha.at(x, y, 0);
                        n += 1.0;
                    }
                small.at(i, j, 0) = float(c / n);
                small_alpha.at(i, j, 0) = float(a / n);
            }
    });
    ImageF cover = imaging::gaussian_blur(small, sigma_px / 4.0, ctx);
    const ImageF support = imaging::gaussian_blur(small_alpha, sigma_px / 4.0, ctx);
    // Where the blur has little support (deep in a large sun mask, or far below the sky) the
    // cover is pushed in from around (push-pull), not taken as clear.
    ImageF hole(cover.width(), cover.height(), 1, 0.0f);
    bool holes = false;
    for (std::size_t i = 0; i < cover.size(); ++i) {
        const float a = support.data()[i];
        cover.data()[i] = a > 1e-3f ? std::min(1.0f, cover.data()[i] / a) : 0.0f;
        hole.data()[i] = std::clamp(1.0f - a / 0.05f, 0.0f, 1.0f);
        holes = holes || hole.data()[i] > 0.0f;
    }
    return holes ? push_pull_fill(cover, hole, ctx) : cover;
}

void az_el(const glm::dvec3& d, double& az, double& el) {
    el = std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg;
    az = std::atan2(d.x, d.y) / kDeg;
}

namespace {
double disc_visibility_impl(const RelightPlan::Data& p, const glm::dvec3& sun, double el, bool through_mask) {
    double px, py;
    const int w = p.w, h = p.h;
    if (!p.camera.project(sun, px, py) || px < 0 || py < 0 || px >= w || py >= h) return el > 0 ? 1.0 : 0.0;
    const ImageF& alpha = p.scene->sky_alpha;
    const ImageF* cloud = through_mask && !p.scene->cloud_mask.empty() ? &p.scene->cloud_mask : nullptr;
    const double rad = std::max(2.0, p.disc_radius_px) + 1.0;
    double vis = 0.0, n = 0.0;
    for (int y = std::max(0, int(py - rad)); y <= std::min(h - 1, int(py + rad)); ++y)
        for (int x = std::max(0, int(px - rad)); x <= std::min(w - 1, int(px + rad)); ++x) {
            if (glm::dot(p.camera.direction(x + 0.5, y + 0.5), sun) < p.cos_disc) continue;
            vis += alpha.at(x, y, 0) * (1.0 - (cloud ? cloud->at(x, y, 0) : 0.0));
            n += 1.0;
        }
    if (n > 0) return vis / n;
    // A disc narrower than a pixel (a reduced-scale frame, a small --sun-size) covers no pixel
    // centre: the pixel it lies in decides, as at full size the disc's own pixels do.
    const int x = std::clamp(int(px), 0, w - 1), y = std::clamp(int(py), 0, h - 1);
    return alpha.at(x, y, 0) * (1.0 - (cloud ? cloud->at(x, y, 0) : 0.0));
}
}  // namespace

double disc_visibility(const RelightPlan::Data& p, const glm::dvec3& sun, double el) {
    return disc_visibility_impl(p, sun, el, true);
}

double disc_visibility_alpha(const RelightPlan::Data& p, const glm::dvec3& sun, double el) {
    return disc_visibility_impl(p, sun, el, false);
}

// Light on the foreground's surfaces from the sun (scaled by its visible fraction `vis`)
// and the sky. "up": a horizontal ground, E = E_sun(normal incidence) sin(e) + E_sky. A
// landscape is not a plane: with "hemisphere" the surface normals are spread uniformly over
// the upper hemisphere, and the mean of max(0, n.l) over them is (1 + sin e) / 4 (1/2 with the
// sun at the zenith, 1/4 at the horizon, where a wall facing it still takes it full on), and
// the mean of the sky's view factor (1 + n.up) / 2 is 3/4. So a low sun loses its light far
// more slowly than on a horizontal plane, and the scene keeps the sun's (reddened) colour
// rather than the sky's blue; the change stays monotonic in the elevation.
void surface_light(const RelightPlan::Data& p, const glm::dvec3& sun, glm::dvec3& direct, glm::dvec3& diffuse) {
    const glm::dvec3 up = glm::normalize(p.camera_pos);
    atmosphere::Rgb e_normal, e_sky;
    // Normal = the sun: the direct term at normal incidence (cosine 1, horizon fade kept).
    p.sky->sun_and_sky_irradiance(p.camera_pos, sun, sun, e_normal, e_sky);
    atmosphere::Rgb e_up, e_sky_up;
    p.sky->sun_and_sky_irradiance(p.camera_pos, up, sun, e_up, e_sky_up);
    const double sin_e = std::max(0.0, glm::dot(up, sun));
    if (p.hemisphere_normals) {
        direct = e_normal * (0.25 * (1.0 + sin_e));
        diffuse = e_sky_up * 0.75;
    } else {
        direct = e_up;
        diffuse = e_sky_up;
    }
}

glm::dvec3 ground_irradiance(const RelightPlan::Data& p, const glm::dvec3& sun, double vis) {
    glm::dvec3 direct, diffuse;
    surface_light(p, sun, direct, diffuse);
    return direct * vis + diffuse;
}

double direct_illuminance(const RelightPlan::Data& p, const glm::dvec3& sun) {
    glm::dvec3 direct, diffuse;
    surface_light(p, sun, direct, diffuse);
    return std::max(0.0, 0.2126 * direct.x + 0.7152 * direct.y + 0.0722 * direct.z);
}

void sample_log_distance_grid(const ImageF& values, int step, double near, double far, int bins, int per_bin, int x,
                              int y, float depth_m, float* out) {
    const int gw = values.width(), gh = values.height();
    const float fx = std::min(float(x) / float(step), float(gw - 1)), fy = std::min(float(y) / float(step), float(gh - 1));
    const int x0 = std::min(int(fx), std::max(0, gw - 2)), y0 = std::min(int(fy), std::max(0, gh - 2));
    const int x1 = std::min(x0 + 1, gw - 1), y1 = std::min(y0 + 1, gh - 1);
    const float tx = fx - float(x0), ty = fy - float(y0);
    const float d = std::clamp(depth_m, float(near), float(far));
    const float fb = float(std::log(d / near) / std::log(far / near) * (bins - 1));
    const int b0 = std::min(int(fb), bins - 2);
    const float tb = fb - float(b0);
    for (int c = 0; c < per_bin; ++c) {
        const auto at = [&](int i, int j) {
            const float* v = values.pixel(i, j);
            return v[b0 * per_bin + c] + tb * (v[(b0 + 1) * per_bin + c] - v[b0 * per_bin + c]);
        };
        const float top = at(x0, y0) + tx * (at(x1, y0) - at(x0, y0));
        const float bot = at(x0, y1) + tx * (at(x1, y1) - at(x0, y1));
        out[c] = top + ty * (bot - top);
    }
}

void AerialGrid::sample(int x, int y, float depth_m, float out[3]) const {
    sample_log_distance_grid(values, kStep, kNear, kFar, kBins, 3, x, y, depth_m, out);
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

analysis::Scene scene_at_scale(const analysis::Scene& sc, int k, const ExecContext& ctx) {
    analysis::Scene o;
    o.photo_path = sc.photo_path;
    o.photo_hash = sc.photo_hash;
    o.sun = sc.sun;
    o.ghosts = sc.ghosts;
    o.horizon = sc.horizon;
    o.camera = sc.camera;  // angles: unchanged by scale
    o.sky = sc.sky;
    o.clouds = sc.clouds;
    o.stats = sc.stats;
    o.depth_info = sc.depth_info;
    o.settings = sc.settings;
    // Pixel quantities scale by 1 / k (continuous coordinates, so x / k is the same point).
    const double f = 1.0 / k;
    o.sun.x = sc.sun.x * f;
    o.sun.y = sc.sun.y * f;
    o.sun.radius_px = sc.sun.radius_px * f;
    o.sun.area_px = std::int64_t(std::llround(double(sc.sun.area_px) * f * f));
    for (analysis::FlareGhost& g : o.ghosts) {  // the profiles are per radius: unchanged
        g.x *= f;
        g.y *= f;
        g.radius_px *= f;
    }
    o.horizon.rho_px = sc.horizon.rho_px * f;
    o.horizon.y_left_px = sc.horizon.y_left_px * f;
    o.horizon.y_right_px = sc.horizon.y_right_px * f;
    // Maps: box means of k x k blocks; the binary ones stay binary (a block is in when at
    // least half of it was).
    const auto mean = [&](const ImageF& m) { return m.empty() ? ImageF() : imaging::downsample(m, k, ctx); };
    const auto binary = [&](const ImageF& m) {
        ImageF b = mean(m);
        for (float& v : b.data()) v = v >= 0.5f ? 1.0f : 0.0f;
        return b;
    };
    o.sky_mask = binary(sc.sky_mask);
    o.sky_alpha = mean(sc.sky_alpha);
    o.sun_mask = binary(sc.sun_mask);
    o.cloud_binary = binary(sc.cloud_binary);
    o.cloud_mask = mean(sc.cloud_mask);
    o.depth = mean(sc.depth);
    o.depth_refined = mean(sc.depth_refined);
    o.width = (sc.width + k - 1) / k;
    o.height = (sc.height + k - 1) / k;
    return o;
}

Status check_plan_settings(const RelightPlan::Data& p, const RelightSettings& s) {
    if (s.sky.altitude_m != p.altitude_m || s.sun.size != p.sun_size ||
        s.sun.default_elevation_deg != p.default_elevation_deg || s.sun.default_azimuth_deg != p.default_azimuth_deg ||
        s.sun.guess_original != p.guess_original_sun || s.aerial.enabled != p.aerial_requested ||
        (s.foreground.normals == "hemisphere") != p.hemisphere_normals || s.quality.scale != p.scale ||
        s.clouds.mode != p.clouds_mode || s.lighting.shadows != p.lighting_shadows ||
        s.lighting.shafts != p.lighting_shafts)
        return Status::invalid_argument(
            "relight: altitude, sun size, default sun, aerial perspective, foreground normals, quality scale, cloud "
            "mode, shadows or shafts differ from the plan's; make a new plan");
    // Shadows and shafts at the original sun were made through the plan's cloud layer.
    const clouds::CloudVolumeSettings &a = s.clouds.volume, &b = p.lighting_volume;
    if ((p.lighting_shadows || p.lighting_shafts) &&
        (a.base_m != b.base_m || a.top_m != b.top_m || a.type != b.type || a.extinction != b.extinction ||
         a.wind_x_m != b.wind_x_m || a.wind_y_m != b.wind_y_m || s.clouds.coverage != p.lighting_coverage))
        return Status::invalid_argument(
            "relight: with shadows or shafts the cloud layer (base, top, type, density, wind, coverage) must be the "
            "plan's; make a new plan");
    return Status::ok();
}

Status make_plan(const ImageF& full_photo, const analysis::Scene& full_scene, const atmosphere::Sky& sky,
                 const RelightSettings& s, const ExecContext& ctx, RelightPlan& plan, StageTimings* timings,
                 const CloudResources* clouds) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    if (full_photo.width() != full_scene.width || full_photo.height() != full_scene.height)
        return Status::bad_input("the photo is " + std::to_string(full_photo.width()) + "x" +
                                 std::to_string(full_photo.height()) + ", the scene " + std::to_string(full_scene.width) +
                                 "x" + std::to_string(full_scene.height));
    if (full_photo.channels() != 3) return Status::bad_input("the photo must have 3 channels");
    auto d = std::make_shared<RelightPlan::Data>();
    RelightPlan::Data& p = *d;
    p.scale = s.quality.scale;
    if (p.scale > 1) {
        // A reduced-resolution plan (the preview): the photo and the maps box-downsampled,
        // held by the plan; every frame made from it is this size.
        ScopedTimer tm(timings, "Plan: downsample for the quality scale");
        p.scaled_photo = imaging::downsample(full_photo, p.scale, ctx);
        p.scaled_scene = scene_at_scale(full_scene, p.scale, ctx);
        p.photo = &p.scaled_photo;
        p.scene = &p.scaled_scene;
    } else {
        p.photo = &full_photo;
        p.scene = &full_scene;
    }
    const ImageF& photo = *p.photo;
    const analysis::Scene& sc = *p.scene;
    const int w = photo.width(), h = photo.height();
    p.sky = &sky;
    p.altitude_m = s.sky.altitude_m;
    p.default_elevation_deg = s.sun.default_elevation_deg;
    p.default_azimuth_deg = s.sun.default_azimuth_deg;
    p.guess_original_sun = s.sun.guess_original;
    p.sun_size = s.sun.size;
    p.aerial_requested = s.aerial.enabled;
    p.hemisphere_normals = s.foreground.normals == "hemisphere";
    p.aerial_perspective = s.aerial.enabled && !sc.depth.empty();
    p.w = w;
    p.h = h;
    p.camera_settings.vfov_deg = sc.camera.vfov_deg;
    p.camera_settings.pitch_deg = sc.camera.pitch_deg;
    p.camera_settings.roll_deg = sc.camera.roll_deg;
    p.camera = PinholeCamera(p.camera_settings, w, h);
    const auto& model = sky.luts().model;
    p.camera_pos = glm::dvec3(0.0, 0.0, model.bottom_radius + std::max(s.sky.altitude_m, 0.5));
    p.cos_disc = std::cos(model.sun_angular_radius * s.sun.size);
    p.disc_radius_px = 0.5 * h * model.sun_angular_radius * s.sun.size / std::tan(0.5 * p.camera_settings.vfov_deg * kDeg);

    {
        // The photo's mean sky colour (also the sunless photo's sun guess below).
        ScopedTimer tm(timings, "Plan: sky statistics");
        p.photo_sky = weighted_mean_rgb(photo, sc.sky_alpha, ctx);
        p.sky_weight = p.photo_sky[3];
        p.has_sky = p.sky_weight > 1e-3 * w * h;
        // Per-tile flags of the photo in one pass, AND-combined (order-independent):
        // monochrome (R = G = B everywhere), and display-referred (no value above white: an
        // 8-bit or 16-bit photo; an HDR one records radiance above it; only then does a value
        // at white say "clipped").
        struct Flags {
            bool grey = true, display = true;
        };
        const Flags flags = deterministic_reduce(
            photo.roi(), ctx, Flags{},
            [&](const Roi& r) {
                Flags t;
                for (int y = r.y0; y < r.y1; ++y) {
                    const float* c = photo.row(y) + 3 * r.x0;
                    for (int x = 0; x < r.x1 - r.x0; ++x, c += 3) {
                        t.grey = t.grey && c[0] == c[1] && c[1] == c[2];
                        t.display = t.display && std::max({c[0], c[1], c[2]}) <= 1.0f + 1e-6f;
                    }
                    if (!t.grey && !t.display) break;
                }
                return t;
            },
            [](Flags a, Flags b) { return Flags{a.grey && b.grey, a.display && b.display}; });
        p.grayscale = flags.grey;
        p.display_referred = flags.display;
    }
    // The original sun (camera frame: azimuth 0 = view direction, since yaw = 0).
    // A sunless photo: the default sun, at the height its sky suggests (sun_guess.cpp)
    // unless the settings fix it.
    p.el0 = s.sun.default_elevation_deg;
    p.az0 = s.sun.default_azimuth_deg;
    p.original_sun = "default";
    if (sc.sun.present) {
        az_el(p.camera.direction(sc.sun.x, sc.sun.y), p.az0, p.el0);
        p.original_sun = "photo";
    } else if (s.sun.guess_original && sc.sky.sky_fraction >= 0.005) {
        const auto& m = p.photo_sky;
        if (m[3] > 0) p.el0 = guess_sun_elevation({m[0] / m[3], m[1] / m[3], m[2] / m[3]});
        p.original_sun = "guessed";
    }
    p.sun0 = direction_from_az_el(p.az0, p.el0);

    constexpr int kSmall = RelightPlan::Data::kSmallFactor;
    {
        ScopedTimer tm(timings, "Plan: sky at the original sun");
        atmosphere::SkyRenderSettings rs;
        rs.width = (w + kSmall - 1) / kSmall;
        rs.height = (h + kSmall - 1) / kSmall;
        rs.projection = atmosphere::Projection::pinhole;
        rs.camera = p.camera_settings;
        rs.altitude_m = s.sky.altitude_m;
        rs.sun_disk = false;
        rs.sun_elevation_deg = p.el0;
        rs.sun_azimuth_deg = p.az0;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(p.cr0, sky, rs, ctx));
    }
    {
        ScopedTimer tm(timings, "Plan: sky statistics");
        p.alpha_small = imaging::downsample(sc.sky_alpha, kSmall, ctx);
        const auto r0_sky = weighted_mean_rgb(p.cr0, p.alpha_small, ctx);
        // Exposure of the renders in photo units (a sky-less photo: middle grey 0.18 for the sky).
        if (p.has_sky && lum3(r0_sky) > 0) {
            p.exposure = lum3(p.photo_sky) / lum3(r0_sky) * (r0_sky[3] / p.sky_weight);
        } else {
            const auto all = weighted_mean_rgb(p.cr0, ImageF(), ctx);
            p.exposure = 0.18 * all[3] / std::max(1e-9, lum3(all));  // all[3] = pixel count
        }
        for (float& v : p.cr0.data()) v *= float(p.exposure);
        // Colour transfer: the rendered-at-original sky's statistics onto the photo's. The
        // photo's are measured here from the photo and its sky alpha (every 4th pixel each
        // way: a mean and a deviation need few, and every other one cost the frame 2-5 ms),
        // not taken from the scene: a bundle's masks may have been edited, and a scene loaded
        // from a bundle once came without them (the transfer mapped every colour to one grey).
        if (p.has_sky) {
            lab_statistics(p.cr0, p.alpha_small, ctx, p.transfer.src_mean, p.transfer.src_std);
            lab_statistics(photo, sc.sky_alpha, ctx, p.transfer.tgt_mean, p.transfer.tgt_std, 4);
        }
    }
    {
        ScopedTimer tm(timings, "Plan: transfer grid");
        p.f0 = transfer_grid(p.cr0, p.transfer, w, h, ctx);
    }
    if (!sc.cloud_mask.empty()) {
        ScopedTimer tm(timings, "Plan: cloud split");
        // At 1/4 size (the blur is wide), normalised by the sky alpha (cloud_cover).
        const ImageF cover = cloud_cover(sc.cloud_mask, sc.sky_alpha, sc.sun_mask, 0.02 * h, ctx);
        p.cloud_split = ImageF(cover.width(), cover.height(), 2, 0.0f);
        for (int y = 0; y < cover.height(); ++y)
            for (int x = 0; x < cover.width(); ++x) p.cloud_split.at(x, y, 0) = cover.at(x, y, 0);
    }
    {
        ScopedTimer tm(timings, "Plan: alpha pyramid");
        // The bands span the same photo pixels at every quality scale: a reduced frame has
        // log2(scale) levels fewer than the full one (with the full frame's count its coarse
        // bands were 4x as wide at 1/4 size and blended the sky's fill over a whole island).
        p.alpha_pyramid = gaussian_pyramid(
            sc.sky_alpha, std::max(1, blend_levels(w * p.scale, h * p.scale) - blend_level_drop(p.scale)), ctx);
    }
    if (p.has_sky) {
        // The foreground's own colours carried under its soft edge and into the sky
        // (push-pull from the pixels of alpha <= 0.02; fully from alpha 0.3 on): a frame that
        // brightens or darkens the foreground a lot relights these instead of the photo's sky
        // colours there, which the gain would turn into a glowing (or a dark) fringe along
        // the skyline (relight.cpp).
        // The fill is smooth: push-pull at 1/4 size from 4 x 4 box means of the photo
        // weighted by its known part (no sky colour leaks in); the frame upsamples it and
        // uses it in proportion to the full-size hole (foreground_hole).
        ScopedTimer tm(timings, "Plan: foreground fill");
        const int sw = (w + kSmall - 1) / kSmall, sh = (h + kSmall - 1) / kSmall;
        ImageF colour = ImageF::uninitialized(sw, sh, 3), small_hole = ImageF::uninitialized(sw, sh, 1);
        parallel_ranges(sh, ctx, [&](int j0, int j1) {
            for (int j = j0; j < j1; ++j)
                for (int i = 0; i < sw; ++i) {
                    double sum[3] = {0, 0, 0}, k = 0, n = 0;
                    for (int y = j * kSmall; y < std::min(h, (j + 1) * kSmall); ++y) {
                        const float* a = sc.sky_alpha.row(y);
                        const float* ph = photo.row(y);
                        for (int x = i * kSmall; x < std::min(w, (i + 1) * kSmall); ++x) {
                            const double wk = 1.0 - foreground_hole(a[x]);
                            for (int c = 0; c < 3; ++c) sum[c] += wk * ph[3 * x + c];
                            k += wk;
                            n += 1;
                        }
                    }
                    for (int c = 0; c < 3; ++c) colour.at(i, j, c) = k > 1e-9 ? float(sum[c] / k) : 0.0f;
                    small_hole.at(i, j, 0) = float(1.0 - k / n);
                }
        });
        p.foreground_fill = push_pull_fill(colour, small_hole, ctx);
    }
    if (p.aerial_perspective) {
        ScopedTimer tm(timings, "Plan: aerial perspective");
        p.aerial0 = aerial_grid(p, p.sun0, ctx);
    }
    SUNSHIFT_RETURN_IF_ERROR(plan_clouds(p, s, clouds, ctx, timings));
    p.vis0 = disc_visibility(p, p.sun0, p.el0);
    p.irradiance0 = ground_irradiance(p, p.sun0, p.vis0);
    p.sun_power0 = p.vis0 * direct_illuminance(p, p.sun0);

    // The photo's sun and glare as a layer. Glare (the disc's clipped blob, the lens's halo
    // and the sky's own aureole around it) is not where the new sun is: a moved sun takes
    // it along, and the sky it covered must be restored. Model: photo = P + H(d) + rest on
    // the sky within R = 8 r of the sun (r = the sun mask's radius, within 2-10 % of the
    // height), P a smooth background (per channel, a quadratic in x and y fitted by least
    // squares to the sky between 4 r and R, where the halo is faint), H a radial profile
    // (the mean excess over P per ring of sky pixels, non-increasing outward, tapered to 0
    // from 6 r to R). The layer is G = alpha x clamp(photo - P, 0, H(d)): taken out, the sky
    // there is P plus whatever was not radial (rays, ghosts), and no disc or ring is left
    // (a window of 2.5 r with a push-pull fill left a dark disc inside the rest of the halo).
    // HYTA marks the bright halo as cloud; near the old sun the frame treats such "clouds"
    // as clear sky once the sun has moved (relight.cpp).
    if (sc.sun.present && p.has_sky) {
        ScopedTimer tm(timings, "Plan: glare layer");
        p.sun0_px = sc.sun.x;
        p.sun0_py = sc.sun.y;
        const double r = std::clamp(sc.sun.radius_px, 0.02 * h, 0.1 * h);
        const double r_fit = kHaloFit * r, r_out = kHaloOut * r, r_taper = kHaloTaper * r;
        // Is the "cloud" HYTA finds at the sun its halo (white glare reads as cloud), or
        // cloud? Halo when the sky 4 to 8 sun radii around is not mostly cloud (cover at
        // most 0.6, alpha-weighted, on the split's 1/4-size grid): then the glare layer takes
        // all of the halo out and the frame clears that "cloud" once the sun moves. In an
        // overcast both would leave a blue hole or a dark blob where the sun was.
        if (!p.cloud_split.empty()) {
            const ImageF& split = p.cloud_split;
            double cover = 0.0, weight = 0.0;
            for (int j = 0; j < split.height(); ++j)
                for (int i = 0; i < split.width(); ++i) {
                    const double dx = kSmall * (i + 0.5) - p.sun0_px, dy = kSmall * (j + 0.5) - p.sun0_py;
                    const double radii = std::sqrt(dx * dx + dy * dy) / r;
                    if (radii < kHaloFit || radii > kHaloOut) continue;
                    const double a = p.alpha_small.at(i, j, 0);
                    cover += a * split.at(i, j, 0);
                    weight += a;
                }
            p.has_cloud_halo = !(weight > 0.0 && cover / weight > 0.6);
        }
        const ImageF& alpha = sc.sky_alpha;
        const ImageF* cover_map = p.cloud_split.empty() ? nullptr : &p.cloud_split;
        const auto dist = [&](int x, int y) {
            const double dx = x + 0.5 - p.sun0_px, dy = y + 0.5 - p.sun0_py;
            return std::sqrt(dx * dx + dy * dy);
        };
        const int gx0 = std::max(0, int(p.sun0_px - r_out)), gx1 = std::min(w, int(p.sun0_px + r_out) + 1);
        const int gy0 = std::max(0, int(p.sun0_py - r_out)), gy1 = std::min(h, int(p.sun0_py + r_out) + 1);
        // 1. Background P: normal equations of the 6 quadratic terms in u = (x - sx) / R,
        // v = (y - sy) / R over sky pixels (alpha > 0.5) between 4 r and R, every 4th pixel
        // each way (a quadratic needs few); rows summed in a fixed order.
        const auto uv = [&](double x, double y, double& u, double& v) {
            u = (x - p.sun0_px) / r_out;
            v = (y - p.sun0_py) / r_out;
        };
        QuadraticFit3 fit;
        // The samples' range per channel bounds P: a ring cut off by the frame on one side
        // (a sun near its edge) leaves the quadratic unconstrained there, and its
        // extrapolation above every sample kept the glow on that side (a bright crescent
        // beside the hazy city square's old sun).
        float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
        for (int y = gy0; y < gy1; y += 4)
            for (int x = gx0; x < gx1; x += 4) {
                const double dd = dist(x, y);
                if (dd < r_fit || dd > r_out || alpha.at(x, y, 0) <= 0.5f) continue;
                if (!sc.sun_mask.empty() && sc.sun_mask.at(x, y, 0) > 0.5f) continue;
                double u, v;
                uv(x + 0.5, y + 0.5, u, v);
                const float* px = photo.pixel(x, y);
                fit.add(u, v, px);
                for (int c = 0; c < 3; ++c) {
                    lo[c] = std::min(lo[c], px[c]);
                    hi[c] = std::max(hi[c], px[c]);
                }
            }
        const bool fitted = fit.weight() >= 64 && fit.solve();
        if (fitted && gx1 > gx0 && gy1 > gy0) {
            const auto background = [&](int x, int y, float out[3]) {
                double u, v, c[3];
                uv(x + 0.5, y + 0.5, u, v);
                fit.eval(u, v, c);
                for (int k = 0; k < 3; ++k) out[k] = std::clamp(float(c[k]), std::max(0.0f, lo[k]), std::min(1.0f, hi[k]));
            };
            const int bins = std::clamp(int(r_out / 2.0), 8, 2048);
            const double bin_px = r_out / bins;
            // Ring sums on every other pixel each way, in fixed chunks of rows whose partials
            // are added in chunk order (deterministic for any thread count).
            constexpr int kChunk = 32;
            const int chunks = (gy1 - gy0 + kChunk - 1) / kChunk;
            struct Rings {
                std::vector<double> sum, cnt;
            };
            const auto ring_pass = [&](auto&& per_pixel) {
                std::vector<Rings> part(static_cast<std::size_t>(chunks));
                parallel_ranges(chunks, ctx, [&](int c0, int c1) {
                    for (int k = c0; k < c1; ++k) {
                        Rings& rg = part[std::size_t(k)];
                        rg.sum.assign(std::size_t(bins) * 3, 0.0);
                        rg.cnt.assign(std::size_t(bins), 0.0);
                        for (int y = gy0 + k * kChunk; y < std::min(gy1, gy0 + (k + 1) * kChunk); ++y)
                            per_pixel(y, rg);
                    }
                });
                Rings total{std::vector<double>(std::size_t(bins) * 3, 0.0), std::vector<double>(std::size_t(bins), 0.0)};
                for (const Rings& rg : part)
                    for (std::size_t i = 0; i < rg.sum.size(); ++i) {
                        total.sum[i] += rg.sum[i];
                        if (i < rg.cnt.size()) total.cnt[i] += rg.cnt[i];
                    }
                return total;
            };
            // A radial mean profile from ring sums: non-increasing outward; bins before the
            // first sky pixel (the centre behind a ridge) take the first value.
            const auto profile_of = [&](const Rings& rg, std::vector<float>& out) {
                out.assign(std::size_t(bins) * 3, 0.0f);
                for (int c = 0; c < 3; ++c) {
                    float prev = -1.0f;
                    int first = -1;
                    for (int b = 0; b < bins; ++b) {
                        const std::size_t i = std::size_t(b) * 3 + std::size_t(c);
                        const bool have = rg.cnt[std::size_t(b)] > 0;
                        if (have && first < 0) first = b;
                        float v = have ? float(rg.sum[i] / rg.cnt[std::size_t(b)]) : prev;
                        v = std::max(v, 0.0f);
                        if (prev >= 0.0f) v = std::min(v, prev);
                        out[i] = v;
                        if (have || prev >= 0.0f) prev = v;
                    }
                    for (int b = 0; b < first; ++b) out[std::size_t(b) * 3 + std::size_t(c)] = out[std::size_t(first) * 3 + std::size_t(c)];
                }
            };
            // The ring of (x, y), -1 beyond R.
            const auto ring_of = [&](int x, int y) {
                const int bin = int(dist(x, y) / bin_px);
                return bin < bins ? bin : -1;
            };
            // 2. The radial profile H of the excess over P, tapered to 0 from 6 r to R.
            const Rings excess = ring_pass([&](int y, Rings& rg) {
                if ((y - gy0) & 1) return;
                for (int x = gx0; x < gx1; x += 2) {
                    const double a = alpha.at(x, y, 0);
                    const int bin = a > 0.5 ? ring_of(x, y) : -1;
                    if (bin < 0) continue;
                    float bg[3];
                    background(x, y, bg);
                    for (int c = 0; c < 3; ++c) rg.sum[std::size_t(bin) * 3 + std::size_t(c)] += photo.at(x, y, c) - bg[c];
                    rg.cnt[std::size_t(bin)] += 1;
                }
            });
            std::vector<float> halo;
            profile_of(excess, halo);
            for (int b = 0; b < bins; ++b) {
                const double rc = (b + 0.5) * bin_px;
                const double u = std::clamp((r_out - rc) / (r_out - r_taper), 0.0, 1.0);
                for (int c = 0; c < 3; ++c) halo[std::size_t(b) * 3 + std::size_t(c)] *= float(u * u * (3.0 - 2.0 * u));
            }
            // 3. The layer G, and (every other pixel) the ring sums of its screen form
            // G / (1 - P), the profile drawn around a moved sun; 1 - P at least 1/4, or a
            // channel the sky nearly fills (a red evening sky) would paint a red disc.
            p.glare.x0 = gx0;
            p.glare.y0 = gy0;
            p.glare.values = ImageF::uninitialized(gx1 - gx0, gy1 - gy0, 3);
            p.glare_foreground.x0 = gx0;
            p.glare_foreground.y0 = gy0;
            p.glare_foreground.values = ImageF::uninitialized(gx1 - gx0, gy1 - gy0, 3);
            const Rings screen = ring_pass([&](int y, Rings& rg) {
                const bool sample_row = ((y - gy0) & 1) == 0;
                float* o = p.glare.values.row(y - gy0);
                float* of = p.glare_foreground.values.row(y - gy0);
                for (int x = gx0; x < gx1; ++x) {
                    float* g = o + 3 * (x - gx0);
                    g[0] = g[1] = g[2] = 0.0f;
                    const float a = alpha.at(x, y, 0);
                    // The veil over the foreground: the halo's ring value, at most 70 % of
                    // the pixel (the ground under it keeps its own light), that bound eased to
                    // 0 with the halo's taper (6 r to R): an HDR photo's aureole, thousands of
                    // times the ground, is over the bound up to R and took 70 % off a disc of
                    // ground with a hard edge at R. None over an HDR photo's ground (its sun
                    // found by radiance): what rings its sun there is the sky's own aureole,
                    // recorded, not the camera's veil, and the ground under it is unveiled.
                    float* gf = of + 3 * (x - gx0);
                    gf[0] = gf[1] = gf[2] = 0.0f;
                    const int fbin = a < 1.0f && sc.sun.radiance_ratio <= 0.0 ? ring_of(x, y) : -1;
                    if (fbin >= 0) {
                        const double u = std::clamp((r_out - dist(x, y)) / (r_out - r_taper), 0.0, 1.0);
                        const float bound = 0.7f * float(u * u * (3.0 - 2.0 * u));
                        for (int c = 0; c < 3; ++c)
                            gf[c] = (1.0f - a) * std::min(halo[std::size_t(fbin) * 3 + std::size_t(c)],
                                                          bound * std::max(0.0f, photo.at(x, y, c)));
                    }
                    const int bin = a > 0.0f ? ring_of(x, y) : -1;
                    if (bin < 0) continue;
                    float bg[3];
                    background(x, y, bg);
                    // Cloud keeps 3/4 of its excess: bright cumulus around the sun is more
                    // than halo, and taking the ring's mean off it left a dark blob. Not
                    // when that "cloud" is the halo (a sun in clear sky): keeping it left a
                    // bright ring around a dark disc where the sun was. The cover is the
                    // split's (smooth, and filled in over the sun mask, where the analysis
                    // clears the cloud mask): with the mask a large sun in bright cloud lost
                    // all of its excess and left a disc of the fitted background.
                    const float keep = cover_map == nullptr || p.has_cloud_halo
                                           ? 1.0f
                                           : 1.0f - 0.75f * cover_map->at(std::min(x / kSmall, cover_map->width() - 1),
                                                                         std::min(y / kSmall, cover_map->height() - 1), 0);
                    // Within 2 r all of the excess is glare (the clipped core and the bright
                    // zone around it, whose pixels above the ring's mean would otherwise stay
                    // and ring a disc darker than them); from 2 r to 4 r the bound eases to the
                    // ring's mean, which leaves rays and clouds farther out.
                    const double vd = std::clamp((dist(x, y) - 2.0 * r) / (2.0 * r), 0.0, 1.0);
                    const float v = float(vd * vd * (3.0 - 2.0 * vd));
                    for (int c = 0; c < 3; ++c) {
                        const float ex = std::max(0.0f, photo.at(x, y, c) - bg[c]);
                        const float bounded = std::min(ex, halo[std::size_t(bin) * 3 + std::size_t(c)]);
                        g[c] = a * keep * (ex + v * (bounded - ex));
                    }
                    if (!sample_row || ((x - gx0) & 1) || a <= 0.5f || keep < 1.0f - 1e-3f) continue;
                    for (int c = 0; c < 3; ++c)
                        rg.sum[std::size_t(bin) * 3 + std::size_t(c)] += std::min(1.0, g[c] / a / std::max(0.25, 1.0 - bg[c]));
                    rg.cnt[std::size_t(bin)] += 1;
                }
            });
            profile_of(screen, p.glare_profile);
            p.glare_bin_px = bin_px;
            p.glare_radius_px = r_out;
        }
        p.sun_radius_px = r;
        const glm::dvec3 centre = p.sun0;
        p.sun_disc_radiance0 = sky.sun_radiance(p.camera_pos, centre, p.sun0, 1.0);
    }
    if (!p.cloud_split.empty() && p.sun_radius_px > 0) {
        ScopedTimer tm(timings, "Plan: cloud halo");
        // On the split's 1/4-size grid (pixel centres at 4 (i + 0.5)): all of the cover
        // within twice the sun fill's radius (the glare's white "cloud" hugs the clipped
        // fill: midday clear's reaches 1.9 fill radii, and a Gaussian from the centre kept a
        // quarter of it, a white blob once the sun had set), then a Gaussian 4 sun radii
        // wide (at least 0.08 h) beyond that core.
        const double core = 2.0 * std::max(sc.sun.radius_px, p.sun_radius_px);
        const double big_r = kHaloClear * p.sun_radius_px, inv2 = 1.0 / (big_r * big_r);
        ImageF& split = p.cloud_split;
        // Only a sun in clear sky (has_cloud_halo, decided with the glare layer).
        for (int j = 0; j < split.height() && p.has_cloud_halo; ++j)
            for (int i = 0; i < split.width(); ++i) {
                const double dx = kSmall * (i + 0.5) - p.sun0_px, dy = kSmall * (j + 0.5) - p.sun0_py;
                const double beyond = std::max(0.0, std::sqrt(dx * dx + dy * dy) - core);
                const double q = beyond * beyond * inv2;
                split.at(i, j, 1) = q < 9.0 ? float(split.at(i, j, 0) * std::exp(-q)) : 0.0f;
            }
    }
    if (!sc.ghosts.empty()) {
        ScopedTimer tm(timings, "Plan: flare ghosts");
        // The photo sun's lens-flare ghosts (analysis/flare_ghosts.cpp) as one layer of
        // light over the ground: each ghost's ring x sector profile, bilinearly interpolated,
        // summed, times (1 - alpha), at most 80 % of the pixel (the ground under
        // a ghost keeps its own light). Taken off the foreground, times the move, with the
        // glare veil.
        double bx0 = 1e300, by0 = 1e300, bx1 = -1e300, by1 = -1e300;
        constexpr int kRings = analysis::FlareGhost::kGhostRings, kSectors = analysis::FlareGhost::kGhostSectors;
        for (const analysis::FlareGhost& g : sc.ghosts) {
            const double reach = kRings * analysis::FlareGhost::kGhostRingStep * g.radius_px;
            bx0 = std::min(bx0, g.x - reach);
            by0 = std::min(by0, g.y - reach);
            bx1 = std::max(bx1, g.x + reach);
            by1 = std::max(by1, g.y + reach);
        }
        const int gx0 = std::clamp(int(std::floor(bx0)), 0, w), gx1 = std::clamp(int(std::ceil(bx1)) + 1, 0, w);
        const int gy0 = std::clamp(int(std::floor(by0)), 0, h), gy1 = std::clamp(int(std::ceil(by1)) + 1, 0, h);
        if (gx1 > gx0 && gy1 > gy0) {
            p.flare_ghosts.x0 = gx0;
            p.flare_ghosts.y0 = gy0;
            p.flare_ghosts.values = ImageF(gx1 - gx0, gy1 - gy0, 3);
            parallel_tiles(Roi{gx0, gy0, gx1, gy1}, ctx, [&](const Tile& tile) {
                for (int y = tile.roi.y0; y < tile.roi.y1; ++y) {
                float* o = p.flare_ghosts.values.row(y - gy0);
                for (int x = tile.roi.x0; x < tile.roi.x1; ++x) {
                    const float a = sc.sky_alpha.empty() ? 0.0f : sc.sky_alpha.at(x, y, 0);
                    if (a >= 1.0f) continue;
                    float v[3] = {0.0f, 0.0f, 0.0f};
                    for (const analysis::FlareGhost& g : sc.ghosts) {
                        // Bilinear in the ring (centres at (i + 0.5) steps; before the first,
                        // the first's value) and, around the circle, the sector (centres at
                        // k 360 / n degrees from +x towards +y).
                        const double dx = x + 0.5 - g.x, dy = y + 0.5 - g.y;
                        const double u = std::hypot(dx, dy) / (analysis::FlareGhost::kGhostRingStep * g.radius_px) - 0.5;
                        if (u >= kRings - 1) continue;
                        const int i0 = std::max(0, int(std::floor(u)));
                        const float t = float(std::clamp(u - i0, 0.0, 1.0));
                        double wa = std::atan2(dy, dx) / (2.0 * std::numbers::pi) * kSectors;
                        wa -= kSectors * std::floor(wa / kSectors);
                        const int s0 = std::min(kSectors - 1, int(wa)), s1 = (s0 + 1) % kSectors;
                        const float ts = float(wa - s0);
                        const auto at = [&](int ring, int sector, int c) {
                            return g.profile[std::size_t((ring * kSectors + sector) * 3 + c)];
                        };
                        for (int c = 0; c < 3; ++c)
                            v[c] += (1.0f - t) * ((1.0f - ts) * at(i0, s0, c) + ts * at(i0, s1, c)) +
                                    t * ((1.0f - ts) * at(i0 + 1, s0, c) + ts * at(i0 + 1, s1, c));
                    }
                    float* q = o + 3 * (x - gx0);
                    for (int c = 0; c < 3; ++c)
                        q[c] = (1.0f - a) * std::min(v[c], 0.8f * std::max(0.0f, photo.at(x, y, c)));
                }
                }
            });
        }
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
    // Last: they need the original sun's visibility, the clouds and their halo part.
    plan_caster_cover(p);
    SUNSHIFT_RETURN_IF_ERROR(plan_lighting(p, s, ctx, timings));
    // Cancelled work skipped tiles: such a plan is incomplete and is not handed out.
    if (ctx.cancelled()) return Status::cancelled("make_plan: cancelled");
    plan = RelightPlan(std::move(d));
    return Status::ok();
}

}  // namespace sunshift::render
