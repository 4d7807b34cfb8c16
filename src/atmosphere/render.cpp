// Sky images (pinhole, lat-long, fisheye) from the atmosphere LUTs.
#include <sunshift/atmosphere/render.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <sunshift/core/parallel.h>

namespace sunshift::atmosphere {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// View direction of pixel centre (px, py); false when the pixel is outside the projection.
bool view_direction(const SkyRenderSettings& s, const PinholeCamera& cam, double px, double py,
                    glm::dvec3& dir) {
    switch (s.projection) {
        case Projection::pinhole: dir = cam.direction(px, py); return true;
        case Projection::equirect: {
            const double az = (px / s.width - 0.5) * 360.0;
            const double el = 90.0 - py / s.height * 180.0;
            dir = direction_from_az_el(az, el);
            return true;
        }
        case Projection::fisheye: {
            const double size = std::min(s.width, s.height);
            const double x = (px - 0.5 * s.width) / (0.5 * size);
            const double y = (py - 0.5 * s.height) / (0.5 * size);
            const double rad = std::sqrt(x * x + y * y);
            if (rad > 1.0) return false;
            const double zenith = rad * 90.0;
            // Azimuth 0 up, 90 to the left (looking up at the sky).
            const double az = std::atan2(-x, -y) / kDeg;
            dir = direction_from_az_el(az, 90.0 - zenith);
            return true;
        }
    }
    return false;
}

}  // namespace

Status validate(const SkyRenderSettings& s) {
    if (s.width < 1 || s.height < 1 || s.width > 32768 || s.height > 32768)
        return Status::invalid_argument("sky: width and height must be in [1, 32768]");
    if (!(s.sun_elevation_deg >= -90 && s.sun_elevation_deg <= 90))
        return Status::invalid_argument("sky: sun elevation must be in [-90, 90] degrees");
    if (!(s.altitude_m >= 0 && s.altitude_m <= 1e5))
        return Status::invalid_argument("sky: altitude must be in [0, 100000] m");
    if (!(s.sun_size_scale > 0 && s.sun_size_scale <= 50))
        return Status::invalid_argument("sky: sun size scale must be in (0, 50]");
    if (!(s.camera.vfov_deg > 0 && s.camera.vfov_deg < 179))
        return Status::invalid_argument("sky: vertical field of view must be in (0, 179) degrees");
    return Status::ok();
}

Rgb view_radiance(const Sky& sky, const glm::dvec3& camera, const glm::dvec3& v,
                  const glm::dvec3& sun, bool sun_disk, double sun_size_scale) {
    const AtmosphereModel& m = sky.luts().model;
    const double r = glm::length(camera), mu = glm::dot(camera, v) / r;
    if (ray_hits_ground(m, r, mu)) {
        const double d = distance_to_bottom(m, r, mu);
        const glm::dvec3 point = camera + v * d;
        Rgb t_ground, e_sun, e_sky;
        const Rgb in_scatter = sky.sky_radiance_to_point(camera, point, sun, &t_ground);
        sky.sun_and_sky_irradiance(point, glm::normalize(point), sun, e_sun, e_sky);
        return in_scatter + t_ground * (m.ground_albedo / kPi) * (e_sun + e_sky);
    }
    Rgb l = sky.sky_radiance(camera, v, sun);
    if (sun_disk) l += sky.sun_radiance(camera, v, sun, sun_size_scale);
    return l;
}

Status render_sky(ImageF& out, const Sky& sky, const SkyRenderSettings& s, const ExecContext& ctx) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    const AtmosphereModel& m = sky.luts().model;
    // Reuse the caller's buffer when it already has the size (interactive previews render
    // many frames; fresh 13 MB buffers cost page faults every frame).
    if (out.width() != s.width || out.height() != s.height || out.channels() != 3)
        out = ImageF(s.width, s.height, 3);
    const PinholeCamera cam(s.camera, s.width, s.height);
    const glm::dvec3 camera(0.0, 0.0, m.bottom_radius + std::fmax(s.altitude_m, 0.5));
    const glm::dvec3 sun = direction_from_az_el(s.sun_azimuth_deg, s.sun_elevation_deg);
    parallel_tiles(out.roi(), ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y)
            for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                glm::dvec3 v;
                float* p = out.pixel(x, y);
                if (!view_direction(s, cam, x + 0.5, y + 0.5, v)) {
                    p[0] = p[1] = p[2] = 0.0f;
                    continue;
                }
                const Rgb l = view_radiance(sky, camera, v, sun, s.sun_disk, s.sun_size_scale);
                p[0] = float(l.x);
                p[1] = float(l.y);
                p[2] = float(l.z);
            }
    });
    return Status::ok();
}

}  // namespace sunshift::atmosphere
