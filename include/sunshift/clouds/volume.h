// The cloud volume (paper 5.2, after Schneider 2015): density in a spherical shell on the
// atmosphere's planet, from the noise textures (noise.h), a height profile set by the cloud
// type, and a coverage the caller supplies per sample (the weather field: the photo's soft
// cloud mask projected along the view rays, a painted mask, or procedural).
//
// Positions are in metres in the camera's world frame (camera.h: +z up) with the origin at
// the camera; the planet's centre is at (0, 0, -(R + camera altitude)).
//
// Density at a point of height h in the shell, f = (h - base) / (top - base) in [0, 1]:
//   b  = (R + 1 - F) / (2 - F)          Schneider's remap(R, F - 1, 1, 0, 1) of the shape's
//                                        Perlin-Worley R by its Worley FBM F = .625 G + .25 B
//                                        + .125 A (precombined at load: one channel to sample),
//                                        stretched so that its 2nd..98th percentiles span [0, 1]
//                                        (then coverage c clouds about c of the layer)
//   b *= G(f, T)                         height profile of type T (0 stratus, .5 stratocumulus,
//                                        1 cumulus): smoothstep(0, r, f) (1 - smoothstep(f0, f1, f))
//   b  = c max(0, b - (1 - c)) / c       coverage c: remap(b, 1 - c, 1, 0, 1) c
//   d  = max(0, b - e) / (1 - e)         erosion by the detail FBM D near the camera,
//                                        e = 0.35 mix(D, 1 - D, min(1, 10 f)): wispy at the
//                                        base, billowy above (curl noise distorts D's coordinates)
// times the horizon fade. Extinction is sigma_t = extinction x d per metre.
#pragma once

#include <cmath>
#include <vector>

#include <sunshift/clouds/noise.h>
#include <sunshift/clouds/settings.h>
#include <sunshift/core/allocator.h>

namespace sunshift::clouds {

/// The noise textures as the marcher samples them: one float channel each for the shape
/// (precombined b above) and the detail FBM, padded with a copy of their first texel plane
/// on every axis ((n + 1)^3 floats) so that trilinear taps need no wrap past the base texel;
/// the curl's two channels as floats in [-1, 1] with the same padding.
class CloudNoise {
public:
    CloudNoise() = default;
    CloudNoise(const NoiseTextures& textures, const ExecContext& ctx);
    bool empty() const { return m_shape.empty(); }
    /// Trilinear with wrap; coordinates in periods of the texture (1 = one tile).
    float shape(float u, float v, float w) const { return sample3(m_shape, m_n, u, v, w); }
    /// The shape's next mip level (2 x 2 x 2 means, (n/2 + 1)^3 floats: a fifth of the
    /// memory traffic): what the light samples read, where only the shadow's size matters.
    float shape_coarse(float u, float v, float w) const { return sample3(m_shape1, m_n / 2, u, v, w); }
    int coarse_size() const { return m_n / 2; }
    const float* coarse_data() const { return m_shape1.data(); }
    float detail(float u, float v, float w) const { return sample3(m_detail, m_m, u, v, w); }
    /// Bilinear curl vector in [-1, 1]^2.
    void curl(float u, float v, float out[2]) const;
    /// Bilinear weather noise (the curl potential) in [0, 1].
    float weather(float u, float v) const;

private:
    static float sample3(const std::vector<float, LargeAllocator<float>>& t, int n, float u, float v, float w);
    int m_n = 0, m_m = 0, m_k = 0;
    std::vector<float, LargeAllocator<float>> m_shape, m_shape1, m_detail;
    std::vector<float> m_curl;  // (k + 1)^2 x 3: curl x, curl y, potential
};

/// The shell and the density function above for one set of settings.
class CloudVolume {
public:
    /// `planet_radius_m` and `camera_altitude_m` place the camera; keeps a reference to `noise`.
    CloudVolume(const CloudNoise& noise, const CloudVolumeSettings& settings, double planet_radius_m,
                double camera_altitude_m);

    const CloudVolumeSettings& settings() const { return m_s; }

    /// Height above the ground (m) of a point (camera frame, m), exact in float to about
    /// 1e-7 of the height: |P - C| - R formed as (x^2 + y^2 + 2 R z' + z'^2) / (|P - C| + R).
    float height(const float p[3]) const;
    /// Cosine of the sun's zenith angle at p (height h): (P - C).sun / (R + h).
    float mu_s(const float p[3], float h, const float sun[3]) const {
        return (p[0] * sun[0] + p[1] * sun[1] + (p[2] + m_alt + m_Rf) * sun[2]) / (m_Rf + h);
    }
    /// Height fraction in the shell, < 0 below, > 1 above.
    float shell_fraction(float h) const { return (h - m_base) * m_inv_thickness; }
    /// The height profile G(f, T).
    float profile(float f) const;
    /// Density at p (height fraction f) with coverage c; `detail` adds the erosion.
    float density(const float p[3], float f, float coverage, bool detail) const;
    /// The light samples' density: the coarse shape, no erosion.
    float density_coarse(const float p[3], float f, float coverage) const;
    /// density_coarse at four points (x, y, z each 4 floats) with their coverages, the
    /// height, profile and texel arithmetic four lanes at a time (the same values as four
    /// calls, to float rounding: the lanes follow the scalar operations).
    void density_coarse4(const float* x, const float* y, const float* z, const float* coverage, float* out) const;
    /// Height fractions of four points.
    void shell_fraction4(const float* x, const float* y, const float* z, float* out) const;

    /// The part [t0, t1] (m) of the ray from the camera along unit `dir` inside the shell,
    /// capped at settings.max_distance_m; false if it misses (a ray into the ground).
    bool shell_span(const double dir[3], double& t0, double& t1) const;
    /// The horizon fade of a sample `t` metres away, 1 near .. 0 at fade_end_m.
    float fade(float t) const;

private:
    const CloudNoise& m_noise;
    CloudVolumeSettings m_s;
    double m_R, m_cam_r;  // planet radius, camera's distance from the centre
    float m_Rf, m_alt, m_base, m_top, m_inv_thickness;
    float m_inv_shape, m_inv_detail, m_inv_curl;
    float m_rise, m_fall0, m_fall1;  // the profile for the settings' type
    float m_inv_rise, m_inv_fall, m_fade0, m_inv_fade;
};


// Inline: the marcher calls these for every sample (tens of millions a frame).

namespace detail {
// floor for |u| < 2^31 without the libm call.
inline float floor_fast(float u) {
    const float t = float(int(u));
    return t > u ? t - 1.0f : t;
}

// Coordinate u in periods -> texel i in [0, n) and the fraction (the wrap is u - floor u).
inline void split(float u, int n, int& i, float& f) {
    const float s = (u - floor_fast(u)) * float(n);
    i = int(s);
    if (i >= n) i = n - 1;  // s rounded up to n
    f = s - float(i);
}
inline float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }
}  // namespace detail

inline float CloudNoise::sample3(const std::vector<float, LargeAllocator<float>>& t, int n, float u, float v, float w) {
    int i, j, k;
    float fx, fy, fz;
    detail::split(u, n, i, fx);
    detail::split(v, n, j, fy);
    detail::split(w, n, k, fz);
    const std::size_t np = std::size_t(n) + 1, plane = np * np;
    const float* p = &t[(std::size_t(k) * np + std::size_t(j)) * np + std::size_t(i)];
    const float c00 = p[0] + fx * (p[1] - p[0]);
    const float c10 = p[np] + fx * (p[np + 1] - p[np]);
    const float c01 = p[plane] + fx * (p[plane + 1] - p[plane]);
    const float c11 = p[plane + np] + fx * (p[plane + np + 1] - p[plane + np]);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
}

inline float CloudVolume::height(const float p[3]) const {
    const float z = m_alt + p[2];
    const float q = p[0] * p[0] + p[1] * p[1] + z * (2.0f * m_Rf + z);
    return q / (std::sqrt(q + m_Rf * m_Rf) + m_Rf);
}

inline float CloudVolume::profile(float f) const {
    if (f <= 0.0f || f >= 1.0f) return 0.0f;
    const float a = detail::clamp01(f * m_inv_rise), b = detail::clamp01((f - m_fall0) * m_inv_fall);
    return a * a * (3.0f - 2.0f * a) * (1.0f - b * b * (3.0f - 2.0f * b));  // smoothsteps
}

inline float CloudVolume::density_coarse(const float p[3], float f, float coverage) const {
    if (coverage <= 0.0f) return 0.0f;
    const float g = profile(f);
    if (g <= 0.0f) return 0.0f;
    const float h = f * (m_top - m_base) + m_base;
    const float x = p[0] + float(m_s.wind_x_m), y = p[1] + float(m_s.wind_y_m);
    const float b = m_noise.shape_coarse(x * m_inv_shape, y * m_inv_shape, h * m_inv_shape) * g - (1.0f - coverage);
    return b <= 0.0f ? 0.0f : (b > 1.0f ? 1.0f : b);
}

}  // namespace sunshift::clouds
