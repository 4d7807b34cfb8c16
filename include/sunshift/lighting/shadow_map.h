// The scene in 3D and its shadow map (paper 5.3).
//
// Reconstruction. Pixel (x, y) of the frame lies at P = d(x, y) v(x, y) in the camera's world
// frame (camera.h: origin at the camera, +z up, metres): v the unit view ray through the
// pixel's centre, d the scene's metric depth (analysis/depth.cpp: the distance along the
// ray; the ground-plane prior fixes the scale, camera_height / sin(-e) below the horizon, the
// haze cue above it, or a supplied map). Sky pixels (alpha >= 1/2) have no surface. Clouds are
// not in this mesh: they are the cloud volume, above the foreground and below the sun
// (paper figure 10's order), and cast their shadows through CloudShadowMap (cloud_shadow.h).
//
// Shadow map. An orthographic depth buffer seen from the sun: for the unit direction s
// toward the sun and an orthonormal pair (a, b) across it, a point P maps to the texel
// ((P.a - u0) / du, (P.b - v0) / dv) and to the depth z = -P.s (larger: farther from the
// sun). The window [u0, u0 + N du] x [v0, v0 + M dv] is fitted to the reconstructed points
// (N x M texels with square texels, N or M the map size). The depth grid is rasterised as a
// triangle mesh (two triangles per grid cell of grid_step pixels, none seen edge-on by the
// camera: no triangles across depth discontinuities), keeping the least depth per texel.
// Rasterisation is binned: the mesh's rows are cut into chunks, each chunk's triangles sorted
// into horizontal bands of the map, then each band is filled by one task from the chunks in
// order; the depth test is a minimum, exact in any order, so the map is bit-identical for any
// thread count. Each triangle writes z + bias, bias = texel (bias_texels + min(slope_bias x
// slope, max_slope_bias)), slope its depth change per texel (the classic slope-scaled bias).
//
// Lookup. Visibility of P toward the sun: percentage-closer filtering, the comparisons
// z <= map at (2 r + 1)^2 bilinear taps one texel apart (tent weights over 2 r + 2 texels
// across), z the depth of P's surface plane at each tap's texel (from the surface normal:
// dz = -(n.a du + n.b dv) / (-n.s), its slope at most 20 texels of depth per texel), so that
// the bias need not cover the filter's footprint. Outside the window nothing lies between P
// and the sun: visible.
//
// Bias. Too little and a surface shadows itself (acne: stripes and a half-grey ground where
// the sun grazes it); too much and a shadow starts detached from its caster (peter-panning,
// a gap under a wall's foot of bias / tan(elevation)). The receiver plane takes the filter's
// footprint out of the trade; what is left is the mesh's own error (the grid's triangles join
// every grid_step-th pixel, the receivers are every pixel), which the 1.5 texels + the
// slope-scaled part cover.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <sunshift/core/camera.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/lighting/settings.h>

namespace sunshift::lighting {

/// The foreground's surface points: w x h, 3 channels (x, y, z metres, camera frame) and the
/// mask of pixels that have one (alpha < 1/2, finite depth).
struct SceneGeometry {
    int w = 0, h = 0;
    ImageF position;        ///< 3 channels
    ImageF normal;          ///< 3 channels: surface_normal(.., 2, ..), (0, 0, 0) where it has none
    std::vector<std::uint8_t> valid;  ///< w x h
    double far_m = 0;       ///< farthest surface point from the camera
    bool empty() const { return far_m <= 0; }
};

/// The surface normal at pixel (x, y) (unit, facing the camera) from the points `step`
/// pixels away on each side (one-sided at a gap); false where there are too few.
bool surface_normal(const SceneGeometry& geometry, int x, int y, int step, float n[3]);

/// Reconstruct from the metric depth (metres along the view ray), the sky alpha and the
/// frame's camera (depth and alpha of the camera's size).
SceneGeometry reconstruct(const ImageF& depth, const ImageF& sky_alpha, const PinholeCamera& camera, const ExecContext& ctx);

/// Sun-space axes: s toward the sun, a horizontal across it (or +x for a sun at the zenith), b = s x a.
struct SunFrame {
    glm::dvec3 s{0, 0, 1}, a{1, 0, 0}, b{0, 1, 0};
    explicit SunFrame(const glm::dvec3& sun);
    SunFrame() = default;
};

class ShadowMap {
public:
    ShadowMap() = default;
    /// Build for the scene and the sun direction (camera frame, unit). An empty geometry or a
    /// sun below the ground plane's horizon still builds (everything visible, or nothing
    /// rasterised).
    /// `storage`: memory to reuse for the texels (a previous map's, release_storage()).
    ShadowMap(const SceneGeometry& geometry, const glm::dvec3& sun, const ShadowSettings& settings,
              const ExecContext& ctx, std::vector<float> storage = {});
    /// Give the texels' memory away (the map is empty after).
    std::vector<float> release_storage() {
        m_w = m_h = 0;
        return std::move(m_depth);
    }

    bool empty() const { return m_depth.empty(); }
    /// Visibility toward the sun in [0, 1] of a point (camera frame, metres), PCF filtered.
    /// With the surface's normal `n` (unit, may be null) each tap compares the depth of the
    /// receiver's plane at the tap instead of the point's (receiver-plane depth bias,
    /// Isidoro 2006): a surface the sun grazes then does not shadow itself across the filter.
    float visibility(const float p[3], const float* n = nullptr) const;
    /// The same PCF tap by tap ((2 r + 1)^2 bilinear comparisons: 4 (2 r + 1)^2 texel reads
    /// for visibility()'s (2 r + 2)^2): the reference the fast path is tested against.
    float visibility_taps(const float p[3], const float* n = nullptr) const;
    /// Unfiltered: 1 if the point's depth is at most the map's at its texel (or outside).
    float visibility_point(const float p[3]) const;

    int width() const { return m_w; }
    int height() const { return m_h; }
    double texel_m() const { return m_texel; }
    std::int64_t triangles() const { return m_triangles; }  ///< rasterised
    /// The map's depths (metres; +inf where nothing was drawn) as an image, for --aovs.
    ImageF image() const;
    const SunFrame& frame() const { return m_frame; }

private:
    void to_map(const float p[3], float& u, float& v, float& z) const;
    float compare_bilinear(float u, float v, float z, float dzdu, float dzdv) const;
    void plane_slope(const float* n, float& dzdu, float& dzdv) const;

    SunFrame m_frame;
    float m_a[3] = {}, m_b[3] = {}, m_s[3] = {};
    int m_w = 0, m_h = 0, m_pcf = 1;
    double m_texel = 1.0;
    float m_u0 = 0, m_v0 = 0, m_inv_texel = 1;
    std::int64_t m_triangles = 0;
    std::vector<float> m_depth;  // m_h rows of m_w
};

// Inline: the shafts test a point at every step of every sky ray.
inline void ShadowMap::to_map(const float p[3], float& u, float& v, float& z) const {
    u = ((p[0] * m_a[0] + p[1] * m_a[1] + p[2] * m_a[2]) - m_u0) * m_inv_texel;
    v = ((p[0] * m_b[0] + p[1] * m_b[1] + p[2] * m_b[2]) - m_v0) * m_inv_texel;
    z = -(p[0] * m_s[0] + p[1] * m_s[1] + p[2] * m_s[2]);
}

inline float ShadowMap::visibility_point(const float p[3]) const {
    if (m_depth.empty()) return 1.0f;
    float u, v, z;
    to_map(p, u, v, z);
    const int x = int(std::floor(u)), y = int(std::floor(v));
    if (x < 0 || y < 0 || x >= m_w || y >= m_h) return 1.0f;
    return z <= m_depth[std::size_t(y) * std::size_t(m_w) + std::size_t(x)] ? 1.0f : 0.0f;
}

}  // namespace sunshift::lighting
