// The clouds' shadow (paper 5.3: "we march a ray from the pixel's reconstructed 3D position in
// the sun direction, attenuating the light intensity based on the sampled cloud density").
//
// Every point below the cloud layer on one line along the sun direction s sees the sun
// through the same clouds, so the march depends only on the line: its sun-space coordinates
// (u, v) = (P.a, P.b) (shadow_map.h's SunFrame). The map tabulates, over a window fitted to
// the points that need it (the foreground's surfaces, the light shafts' samples), the
// transmittance
//     T(u, v) = exp(-sum_k sigma_t d(x_k) ds),
// x_k the midpoints of `cloud_steps` equal steps of the line inside the cloud shell (from
// where it leaves the sphere of the cloud base to where it leaves the sphere of the top, at
// most cloud_max_path_m), d the cloud density of every caster (volume x coverage field, the
// light samples' coarse density: shadows need the cloud's shape, not its wisps), sigma_t the
// volume's extinction. Lookups are bilinear. A point inside or above the layer is treated as
// below it (its shadow a little too dark); a line that never meets the base sphere is marched
// through the whole shell.
#pragma once

#include <algorithm>
#include <vector>

#include <glm/vec3.hpp>

#include <sunshift/clouds/march.h>
#include <sunshift/clouds/volume.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/lighting/settings.h>
#include <sunshift/lighting/shadow_map.h>

namespace sunshift::lighting {

/// A cloud layer that casts shadows: its volume and where it has clouds.
struct CloudCaster {
    const clouds::CloudVolume* volume = nullptr;
    const clouds::CoverageField* coverage = nullptr;
};

class CloudShadowMap {
public:
    CloudShadowMap() = default;
    /// Tabulate for the sun `sun` (unit, camera frame) over the sun-space box of `fit` points
    /// (camera frame, metres). `planet_radius_m` and `camera_altitude_m` place the shell.
    CloudShadowMap(const std::vector<CloudCaster>& casters, const glm::dvec3& sun, const std::vector<glm::vec3>& fit,
                   double planet_radius_m, double camera_altitude_m, const ShadowSettings& settings,
                   const ExecContext& ctx);
    bool empty() const { return m_t.empty(); }
    /// Transmittance toward the sun from point p (camera frame, m): 1 without casters.
    float transmittance(const float p[3]) const;
    /// Optical depth along the sun line through p, marched directly (the map's texel value
    /// without the tabulation: tests and references).
    static double optical_depth(const std::vector<CloudCaster>& casters, const glm::dvec3& p, const glm::dvec3& sun,
                                double planet_radius_m, double camera_altitude_m, int steps, double max_path_m);
    ImageF image() const;  ///< the transmittance map, for --aovs
    int width() const { return m_w; }
    int height() const { return m_h; }

private:
    SunFrame m_frame;
    float m_a[3] = {}, m_b[3] = {};
    int m_w = 0, m_h = 0;
    float m_u0 = 0, m_v0 = 0, m_inv_texel = 1;
    std::vector<float> m_t;
};

// Inline: called for every surface pixel and every shaft step.
inline float CloudShadowMap::transmittance(const float p[3]) const {
    if (m_t.empty()) return 1.0f;
    const float u = ((p[0] * m_a[0] + p[1] * m_a[1] + p[2] * m_a[2]) - m_u0) * m_inv_texel - 0.5f;
    const float v = ((p[0] * m_b[0] + p[1] * m_b[1] + p[2] * m_b[2]) - m_v0) * m_inv_texel - 0.5f;
    const float fu = std::clamp(u, 0.0f, float(m_w - 1)), fv = std::clamp(v, 0.0f, float(m_h - 1));
    const int x0 = std::min(int(fu), m_w - 2), y0 = std::min(int(fv), m_h - 2);
    const float tu = fu - float(x0), tv = fv - float(y0);
    const float* r0 = &m_t[std::size_t(y0) * std::size_t(m_w) + std::size_t(x0)];
    const float* r1 = r0 + m_w;
    const float top = r0[0] + tu * (r0[1] - r0[0]), bot = r1[0] + tu * (r1[1] - r1[0]);
    return top + tv * (bot - top);
}

}  // namespace sunshift::lighting
