// Ray marching the cloud volume (paper 5.2 after Schneider 2015; lighting after Hillaire
// 2016 and Wrenninge et al. 2013), one view ray at a time, for one or two suns at once (the
// "keep" mode needs the cloud's light at the photo's sun and at the new one: the density
// samples along the view ray are shared, only the light differs).
//
// Along the view ray, inside the shell's span [t0, t1]: n = steps .. steps_horizon steps
// (more toward the horizon, where the span is long), the first offset by a per-pixel jitter
// in [0, 1) of a step (counter-based, so no banding and no dependence on tiles or threads).
// Empty space is crossed two steps at a time with the cheap density (no detail); the first
// non-empty coarse sample steps back and the march goes on at full resolution with the full
// density, returning to coarse steps after 6 empty ones. Stops at transmittance < 0.01.
//
// At a sample of density d (extinction sigma = sigma_t d), for each sun:
//   tau_L  optical depth toward the sun: light_samples cheap-density samples at distances
//          (k + 1/2) l along the sun direction, each pushed off the axis by a fixed unit
//          vector x 0.4 (k + 1/2) l (a cone: softer shadows than a line), plus one far sample
//          at 18 l of weight 3 l (shadows of distant towers), l = light_step_m;
//   S_sun  = E_sun(h, mu_s) sum_i b^i p(cos theta; c^i g) exp(-a^i tau_L) x (i > 0 ? P : 1)
//          E_sun the direct solar irradiance at the sample (the atmosphere's transmittance:
//          orange, red, then nothing as the sun sets below the cloud), p the dual-lobe
//          Henyey-Greenstein phase w HG(g_f) + (1 - w) HG(g_b), the octaves Wrenninge's
//          multiple-scattering approximation, and P = 1 - exp(-2 sigma_t d l) the "powder"
//          term on the multiple-scattering octaves only: thin wisps and edges gather less
//          multiply scattered light than the cloud's core (Schneider's dark edges);
//          plus the two-stream diffuse light of thick cloud, E_sun diffuse (1 - exp(-tau_L))
//          / (1 + 3/4 (1 - g_f) tau_L) / (4 pi): Eddington's diffuse transmission of a
//          conservative slab, which the octaves (exp(-a^i tau) with a^i >= 1/8) leave near 0
//          under tens of optical depths, where real cloud bases stay grey, not black;
//          the light samples are taken four at a time (SIMD lanes);
//   S_amb  = ambient E_sky(h, mu_s) / pi x (0.5 + 0.5 f): the sky's irradiance as an
//          isotropic radiance, less of it low in the shell (the cloud above shades it);
//   and the step adds T (1 - exp(-sigma ds)) albedo (S_sun + S_amb) to the radiance, the
//   energy-conserving integral of constant in-scatter over the step (Hillaire 2016), and
//   multiplies T by exp(-sigma ds) (Beer-Lambert).
// The depth is the mean distance weighted by each step's share of the opacity.
//
// Light tables and the coverage field are built once per frame; march() is pure.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <sunshift/atmosphere/sky.h>
#include <sunshift/clouds/volume.h>
#include <sunshift/core/camera.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

namespace sunshift::clouds {

/// Sun and sky light in the cloud shell for one sun: the direct solar irradiance at normal
/// incidence and the sky irradiance on a horizontal surface, tabulated over kHeights
/// heights across the shell and kMu values of mu_s (the cosine of the sun's zenith angle at
/// the sample) over [kMuMin, 1], times `scale` (the frame's exposure: photo units).
class CloudLight {
public:
    static constexpr int kHeights = 8, kMu = 256;
    static constexpr float kMuMin = -0.3f;
    CloudLight(const atmosphere::Sky& sky, const CloudVolumeSettings& settings, const glm::dvec3& sun, double scale,
               const ExecContext& ctx);
    /// Light at height h (m) and mu_s: sun[3], sky[3].
    void at(float h, float mu_s, float sun[3], float sky[3]) const;
    const float* sun_dir() const { return m_sun; }

private:
    float m_base, m_top, m_sun[3];
    std::vector<float> m_table;  // [height][mu][sun rgb, sky rgb]
};

/// Where the clouds are, per point: a map over the photo's image (coverage in [0, 1]) seen
/// through the camera, so that a point takes the value of the pixel it projects to (a point
/// behind the camera or outside the frame takes the nearest pixel's; the map is small and
/// smooth: it serves the light samples), or procedural: the weather noise scaled so that
/// about `coverage` of the sky is cloud.
class CoverageField {
public:
    /// Image coverage: `map` (1 channel, any size, stretched over the w x h frame).
    CoverageField(const ImageF& map, const CameraSettings& camera, int w, int h);
    /// Procedural coverage c: clamp(c + 1.6 (n - 0.5)) of the weather noise n at the point.
    CoverageField(const CloudNoise& noise, const CloudVolumeSettings& settings, double coverage);
    /// The same coverage everywhere (the paper's C_w = 1).
    explicit CoverageField(float constant) : m_coverage(constant), m_constant(true) {}
    float at(const float p[3]) const;
    /// Image coverage: points behind the camera or off the frame take `c` instead of the
    /// nearest pixel's (c < 0: the nearest pixel's, the default). The shadows use 0: what the
    /// photo does not show casts no shadow.
    void set_outside(float c) { m_outside = c; }
    /// at() at four points (x, y, z each 4 floats).
    void at4(const float* x, const float* y, const float* z, float* out) const;

private:
    const ImageF* m_map = nullptr;
    const CloudNoise* m_noise = nullptr;
    float m_fwd[3] = {}, m_right[3] = {}, m_up[3] = {};
    float m_kx = 0, m_ky = 0, m_sx = 0, m_sy = 0;  // image plane -> map pixels
    float m_coverage = 0, m_inv_period = 0, m_wind_x = 0, m_wind_y = 0, m_outside = -1;
    bool m_constant = false;
};

/// One view ray's result, photo units when the lights were built with the exposure.
struct MarchResult {
    float radiance[2][3] = {};  ///< in-scattered cloud radiance, per sun (no aerial perspective)
    float transmittance = 1.0f; ///< of the view ray through the clouds
    float depth_m = 0.0f;       ///< opacity-weighted mean distance (0 without cloud)
    int samples = 0;            ///< density evaluations (for --timings statistics)
};

struct MarchInput {
    const CloudVolume* volume = nullptr;
    const CloudLight* lights[2] = {nullptr, nullptr};
    int suns = 1;                          ///< 1 or 2
    const CoverageField* light_coverage = nullptr;  ///< coverage of the light samples
    bool fade = true;                      ///< the horizon fade (off for the photo's own clouds)
};

/// March the ray from the camera along unit `dir` (camera frame) with coverage
/// `view_coverage` along the whole ray (the pixel's; or < 0: the light coverage's value at
/// each sample) and jitter in [0, 1).
void march(const MarchInput& in, const double dir[3], float view_coverage, float jitter, MarchResult& out);

/// Henyey-Greenstein phase function, 1/sr: (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^1.5).
float henyey_greenstein(float cos_theta, float g);

}  // namespace sunshift::clouds
