// Sky images (pinhole, lat-long, fisheye) from the atmosphere LUTs.
#include <sunshift/atmosphere/render.h>

#include <cmath>
#include <numbers>
#include <optional>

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

SkyViewTable::SkyViewTable(const Sky& sky, const glm::dvec3& camera, const glm::dvec3& sun,
                           int width, int height, const ExecContext& ctx)
    : m_width(width), m_height(height) {
    const AtmosphereModel& m = sky.luts().model;
    const double r = glm::length(camera);
    m_up = camera / r;
    m_sin_horizon = -std::sqrt(std::max(0.0, 1.0 - (m.bottom_radius / r) * (m.bottom_radius / r)));
    // Horizontal frame: towards the sun's azimuth, and across (any, if the sun is at zenith).
    glm::dvec3 h = sun - m_up * glm::dot(sun, m_up);
    if (glm::length(h) < 1e-9) h = glm::cross(m_up, glm::dvec3(1, 0, 0));
    if (glm::length(h) < 1e-9) h = glm::cross(m_up, glm::dvec3(0, 1, 0));
    m_sun_h = glm::normalize(h);
    m_side = glm::cross(m_up, m_sun_h);
    for (int i = 0; i < 3; ++i) {
        m_upf[i] = float(m_up[i]);
        m_sun_hf[i] = float(m_sun_h[i]);
        m_sidef[i] = float(m_side[i]);
    }
    m_table.assign(std::size_t(width) * height * 3, 0.0f);
    parallel_tiles(TileGrid(Roi{0, 0, width, height}, 16), ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y)
            for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                glm::dvec3 v;
                direction(double(x), double(y), v);
                const Rgb l = view_radiance(sky, camera, v, sun, false);
                float* p = m_table.data() + (std::size_t(y) * width + x) * 3;
                p[0] = float(l.x);
                p[1] = float(l.y);
                p[2] = float(l.z);
            }
    });
}

// Table index space: column fx in [0, w-1] for u = sin(phi/2) in [0, 1]; rows [0, h/2 - 1]
// the sky from the zenith down to just above the horizon, rows [h/2, h - 1] the ground from
// just below the horizon to the nadir. Within a half, t = sqrt(x) with x the distance in
// sin(elevation) from the horizon normalised to [0, 1]; the horizon itself lies between the
// halves and is never interpolated across.
void SkyViewTable::direction(double fx, double fy, glm::dvec3& v) const {
    const int half = m_height / 2;
    const double u = fx / (m_width - 1);
    const double phi = 2.0 * std::asin(std::min(1.0, u));
    double s;
    if (fy < half) {
        const double t = 1.0 - fy / (half - 1);  // 1 at the zenith row, 0 at the horizon
        s = m_sin_horizon + t * t * (1.0 - m_sin_horizon);
        s = std::min(1.0, s + 1e-7);  // stay strictly above the horizon
    } else {
        const double t = (fy - half) / (half - 1);  // 0 at the horizon, 1 at the nadir
        s = m_sin_horizon - t * t * (1.0 + m_sin_horizon);
        s = std::max(-1.0, s - 1e-7);
    }
    const double c = std::sqrt(std::max(0.0, 1.0 - s * s));
    v = m_up * s + (m_sun_h * std::cos(phi) + m_side * std::sin(phi)) * c;
}

void SkyViewTable::coords(const glm::dvec3& v, double& fx, double& fy) const {
    const int half = m_height / 2;
    const double s = glm::dot(v, m_up);
    const double hx = glm::dot(v, m_sun_h), hy = glm::dot(v, m_side);
    const double hl = std::sqrt(hx * hx + hy * hy);
    // sin(phi / 2) = sqrt((1 - cos phi) / 2).
    const double cos_phi = hl > 1e-12 ? hx / hl : 1.0;
    fx = std::sqrt(std::max(0.0, 0.5 * (1.0 - cos_phi))) * (m_width - 1);
    if (s > m_sin_horizon) {
        const double t = std::sqrt((s - m_sin_horizon) / (1.0 - m_sin_horizon));
        fy = (1.0 - t) * (half - 1);
    } else {
        const double t = std::sqrt((m_sin_horizon - s) / (1.0 + m_sin_horizon));
        fy = half + t * (half - 1);
    }
}

Rgb SkyViewTable::radiance(const glm::dvec3& v) const {
    double fx, fy;
    coords(v, fx, fy);
    const int half = m_height / 2;
    const bool sky = fy < half;
    const int lo = sky ? 0 : half, hi = sky ? half - 1 : m_height - 1;
    fy = std::clamp(fy, double(lo), double(hi));
    fx = std::clamp(fx, 0.0, double(m_width - 1));
    const int x0 = std::min(int(fx), m_width - 2), y0 = std::min(int(fy), hi - 1);
    const float tx = float(fx - x0), ty = float(fy - y0);
    const float* p00 = m_table.data() + (std::size_t(y0) * m_width + x0) * 3;
    const float* p01 = p00 + std::size_t(m_width) * 3;
    Rgb out;
    for (int c = 0; c < 3; ++c)
        out[c] = (1.0f - ty) * ((1.0f - tx) * p00[c] + tx * p00[3 + c]) +
                 ty * ((1.0f - tx) * p01[c] + tx * p01[3 + c]);
    return out;
}

void SkyViewTable::radiance(const float v[3], float out[3]) const {
    // coords() and the bilinear fetch of radiance(), in float.
    const int half = m_height / 2;
    const float sh = float(m_sin_horizon);
    const float s = v[0] * m_upf[0] + v[1] * m_upf[1] + v[2] * m_upf[2];
    const float hx = v[0] * m_sun_hf[0] + v[1] * m_sun_hf[1] + v[2] * m_sun_hf[2];
    const float hy = v[0] * m_sidef[0] + v[1] * m_sidef[1] + v[2] * m_sidef[2];
    const float hl2 = hx * hx + hy * hy;
    const float cos_phi = hl2 > 1e-20f ? hx / std::sqrt(hl2) : 1.0f;
    float fx = std::sqrt(std::max(0.0f, 0.5f * (1.0f - cos_phi))) * float(m_width - 1);
    float fy;
    int lo, hi;
    if (s > sh) {
        fy = (1.0f - std::sqrt((s - sh) / (1.0f - sh))) * float(half - 1);
        lo = 0;
        hi = half - 1;
    } else {
        fy = float(half) + std::sqrt(std::min(1.0f, (sh - s) / (1.0f + sh))) * float(half - 1);
        lo = half;
        hi = m_height - 1;
    }
    fy = std::min(std::max(fy, float(lo)), float(hi));
    fx = std::min(fx, float(m_width - 1));
    const int x0 = std::min(int(fx), m_width - 2), y0 = std::min(int(fy), hi - 1);
    const float tx = fx - float(x0), ty = fy - float(y0);
    const float* p00 = m_table.data() + (std::size_t(y0) * m_width + x0) * 3;
    const float* p01 = p00 + std::size_t(m_width) * 3;
    for (int c = 0; c < 3; ++c)
        out[c] = (1.0f - ty) * ((1.0f - tx) * p00[c] + tx * p00[3 + c]) +
                 ty * ((1.0f - tx) * p01[c] + tx * p01[3 + c]);
}

Status render_sky(ImageF& out, const Sky& sky, const SkyRenderSettings& s, const ExecContext& ctx,
                  const SkyViewTable* shared_table) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    const AtmosphereModel& m = sky.luts().model;
    // Reuse the caller's buffer when it already has the size (interactive previews render
    // many frames; fresh 13 MB buffers cost page faults every frame).
    if (out.width() != s.width || out.height() != s.height || out.channels() != 3)
        out = ImageF::uninitialized(s.width, s.height, 3);  // every pixel is written below
    const PinholeCamera cam(s.camera, s.width, s.height);
    const glm::dvec3 camera(0.0, 0.0, m.bottom_radius + std::fmax(s.altitude_m, 0.5));
    const glm::dvec3 sun = direction_from_az_el(s.sun_azimuth_deg, s.sun_elevation_deg);
    std::optional<SkyViewTable> own_table;
    if (!s.exact && !shared_table) own_table.emplace(sky, camera, sun, 128, 128, ctx);
    const SkyViewTable* table = s.exact ? nullptr : (shared_table ? shared_table : &*own_table);
    const double cos_sun = std::cos(m.sun_angular_radius * s.sun_size_scale);
    if (table && s.projection == Projection::pinhole) {
        // Fast path: the unnormalised ray is affine in the pixel position,
        // d = forward + x' right + y' up, so a row is one vector plus a step per pixel.
        const double aspect = double(s.width) / s.height;
        const double tan_half = std::tan(0.5 * s.camera.vfov_deg * kDeg);
        const glm::dvec3 step = cam.right() * (2.0 / s.width * tan_half * aspect);
        const glm::dvec3 left = cam.forward() - cam.right() * (tan_half * aspect);
        parallel_tiles(out.roi(), ctx, [&](const Tile& t) {
            for (int y = t.roi.y0; y < t.roi.y1; ++y) {
                const glm::dvec3 row = left + cam.up() * ((1.0 - 2.0 * (y + 0.5) / s.height) * tan_half);
                const float r0[3] = {float(row.x), float(row.y), float(row.z)};
                const float st[3] = {float(step.x), float(step.y), float(step.z)};
                for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                    const float k = float(x) + 0.5f;
                    float v[3] = {r0[0] + k * st[0], r0[1] + k * st[1], r0[2] + k * st[2]};
                    const float inv = 1.0f / std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                    v[0] *= inv;
                    v[1] *= inv;
                    v[2] *= inv;
                    float* p = out.pixel(x, y);
                    table->radiance(v, p);
                    if (s.sun_disk) {
                        const glm::dvec3 vd(v[0], v[1], v[2]);
                        if (glm::dot(vd, sun) >= cos_sun) {
                            const Rgb l = sky.sun_radiance(camera, glm::normalize(vd), sun, s.sun_size_scale);
                            p[0] += float(l.x);
                            p[1] += float(l.y);
                            p[2] += float(l.z);
                        }
                    }
                }
            }
        });
        return Status::ok();
    }
    parallel_tiles(out.roi(), ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y)
            for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                glm::dvec3 v;
                float* p = out.pixel(x, y);
                if (!view_direction(s, cam, x + 0.5, y + 0.5, v)) {
                    p[0] = p[1] = p[2] = 0.0f;
                    continue;
                }
                Rgb l;
                if (table) {
                    l = table->radiance(v);
                    if (s.sun_disk && glm::dot(v, sun) >= cos_sun)
                        l += sky.sun_radiance(camera, v, sun, s.sun_size_scale);
                } else {
                    l = view_radiance(sky, camera, v, sun, s.sun_disk, s.sun_size_scale);
                }
                p[0] = float(l.x);
                p[1] = float(l.y);
                p[2] = float(l.z);
            }
    });
    return Status::ok();
}

}  // namespace sunshift::atmosphere
