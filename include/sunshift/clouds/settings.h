// Settings of the volumetric clouds (volume.h, march.h): every field has its unit and range;
// validate() names the one it refuses.
#pragma once

#include <sunshift/core/status.h>

namespace sunshift::clouds {

struct CloudVolumeSettings {
    // Geometry: a shell on the planet (paper 5.2; Schneider's cloud layer).
    double base_m = 1500.0;          ///< cloud base above the ground, [0, 20000] m
    double top_m = 4000.0;           ///< cloud top, > base + 100 m
    double max_distance_m = 150000;  ///< no cloud sample farther from the camera
    /// Horizon fade of added and procedural clouds: density x (1 - smoothstep(start, end, t)),
    /// t the distance; so clouds thin out toward the horizon instead of ending in a seam.
    double fade_start_m = 25000.0, fade_end_m = 90000.0;

    // Shape.
    double type = 0.75;              ///< T_w: 0 stratus, 0.5 stratocumulus, 1 cumulus
    double shape_period_m = 6000;    ///< the 128^3 shape texture repeats every ... m (cells of 1.5 km)
    double detail_period_m = 1500;   ///< the 32^3 detail texture (47 m a texel)
    double curl_period_m = 12000;    ///< the 128^2 curl texture (and the weather noise)
    double curl_m = 300.0;           ///< how far the curl noise pushes the detail lookups, m
    double detail_distance_m = 20000;  ///< detail erosion only for samples nearer than this
    double wind_x_m = 0.0, wind_y_m = 0.0;  ///< offset of the noise field (wind), m

    // Optics.
    double extinction = 0.04;        ///< sigma_t at density 1, per metre (0, 1]
    double albedo = 0.99;            ///< single-scattering albedo, (0, 1]
    double g_forward = 0.8, g_back = -0.5;  ///< dual-lobe Henyey-Greenstein, (-1, 1)
    double forward_weight = 0.5;     ///< of the forward lobe, [0, 1]
    /// Multiple scattering (Wrenninge et al. 2013): octave i scatters with b^i of the light,
    /// sees a^i of the optical depth and c^i of the eccentricity; 1 octave = single scattering.
    int ms_octaves = 4;
    double ms_a = 0.5, ms_b = 0.5, ms_c = 0.5;
    double ambient = 1.0;            ///< scale of the sky's ambient light in the cloud, [0, 4]
    /// Scale of the two-stream diffuse light deep in a cloud (march.h), [0, 4]: what the
    /// octaves miss in thick cloud, where light arrives after tens of scatterings.
    double diffuse = 1.0;

    // Sampling.
    int steps = 64;                  ///< view steps through the shell overhead, [8, 512]
    int steps_horizon = 128;         ///< ... toward the horizon, >= steps
    int light_samples = 6;           ///< cone samples toward the sun (plus one far), [1, 16]
    double light_step_m = 200.0;     ///< the first light step; the k-th is at (k + 0.5) x it
};

Status validate(const CloudVolumeSettings& settings);

}  // namespace sunshift::clouds
