// The clouds' shadow map (include/sunshift/lighting/cloud_shadow.h has the method).
#include <sunshift/lighting/cloud_shadow.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "imaging/filters.h"

namespace sunshift::lighting {
namespace {

// The part [s0, s1] of the line p + s d (d unit) inside the shell between radii rb and rt
// about the centre c, past the base sphere (s0 where the line leaves it; where it misses the
// base sphere, where it enters the top sphere), at most max_path long. False: no shell part.
bool shell_part(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& c, double rb, double rt,
                double max_path, double& s0, double& s1) {
    const glm::dvec3 q = p - c;
    const double b = glm::dot(d, q), qq = glm::dot(q, q);
    const double disc_t = b * b - (qq - rt * rt);
    if (disc_t <= 0.0) return false;
    const double root_t = std::sqrt(disc_t);
    s1 = -b + root_t;  // leaves the top sphere
    const double disc_b = b * b - (qq - rb * rb);
    s0 = disc_b > 0.0 ? -b + std::sqrt(disc_b) : -b - root_t;
    s1 = std::min(s1, s0 + max_path);
    return s1 > s0;
}

}  // namespace

double CloudShadowMap::optical_depth(const std::vector<CloudCaster>& casters, const glm::dvec3& p, const glm::dvec3& sun,
                                     double R, double alt, int steps, double max_path) {
    const glm::dvec3 centre(0.0, 0.0, -(R + alt));
    const int n = std::max(4, (steps + 3) / 4 * 4);
    double tau = 0.0;
    for (const CloudCaster& cc : casters) {
        if (!cc.volume || !cc.coverage) continue;
        const clouds::CloudVolumeSettings& vs = cc.volume->settings();
        double s0, s1;
        if (!shell_part(p, sun, centre, R + vs.base_m, R + vs.top_m, max_path, s0, s1)) continue;
        const double ds = (s1 - s0) / n;
        float sum = 0.0f;
        for (int k = 0; k < n; k += 4) {
            alignas(16) float x[4], y[4], z[4], cov[4], d[4];
            for (int l = 0; l < 4; ++l) {
                const glm::dvec3 q = p + (s0 + (k + l + 0.5) * ds) * sun;
                x[l] = float(q.x);
                y[l] = float(q.y);
                z[l] = float(q.z);
            }
            cc.coverage->at4(x, y, z, cov);
            cc.volume->density_coarse4(x, y, z, cov, d);
            sum += d[0] + d[1] + d[2] + d[3];
        }
        tau += vs.extinction * double(sum) * ds;
    }
    return tau;
}

CloudShadowMap::CloudShadowMap(const std::vector<CloudCaster>& casters, const glm::dvec3& sun,
                               const std::vector<glm::vec3>& fit, double R, double alt, const ShadowSettings& st,
                               const ExecContext& ctx)
    : m_frame(sun) {
    bool any = false;
    for (const CloudCaster& c : casters) any |= c.volume && c.coverage;
    if (!any || fit.empty()) return;
    for (int c = 0; c < 3; ++c) {
        m_a[c] = float(m_frame.a[c]);
        m_b[c] = float(m_frame.b[c]);
    }
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    for (const glm::vec3& p : fit) {
        const double u = glm::dot(glm::dvec3(p), m_frame.a), v = glm::dot(glm::dvec3(p), m_frame.b);
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
    }
    const int n = std::max(2, st.cloud_map_size);
    const double texel = std::max({umax - umin, vmax - vmin, 1.0}) / (n - 2);
    m_w = std::clamp(int(std::ceil((umax - umin) / texel)) + 2, 2, n);
    m_h = std::clamp(int(std::ceil((vmax - vmin) / texel)) + 2, 2, n);
    m_u0 = float(umin - texel);
    m_v0 = float(vmin - texel);
    m_inv_texel = float(1.0 / texel);
    m_t.assign(std::size_t(m_w) * std::size_t(m_h), 1.0f);
    // Each texel's line through its centre, from the point of the line nearest the camera.
    imaging::parallel_ranges(m_h, ctx, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < m_w; ++i) {
                const glm::dvec3 o = (double(m_u0) + (i + 0.5) * texel) * m_frame.a + (double(m_v0) + (j + 0.5) * texel) * m_frame.b;
                const double tau = optical_depth(casters, o, m_frame.s, R, alt, st.cloud_steps, st.cloud_max_path_m);
                m_t[std::size_t(j) * std::size_t(m_w) + std::size_t(i)] = float(std::exp(-tau));
            }
    });
}

ImageF CloudShadowMap::image() const {
    ImageF out(std::max(1, m_w), std::max(1, m_h), 1, 1.0f);
    for (int y = 0; y < m_h; ++y)
        for (int x = 0; x < m_w; ++x) out.at(x, y, 0) = m_t[std::size_t(y) * std::size_t(m_w) + std::size_t(x)];
    return out;
}

}  // namespace sunshift::lighting
