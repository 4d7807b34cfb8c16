// A slow double-precision reference of the atmosphere model: direct numerical integration of
// single and double scattering, with no table. It checks the LUT path (tests) and is the
// "ground truth" of the same model; it is far too slow for rendering.
//
// Single scattering along a view ray from x in direction w (length D to the boundary):
//   L1(x, w) = int_0^D T(x, x_t) sum_s beta_s rho_s(x_t) P_s(w . s) E_sun T_sun(x_t) dt,
// double scattering:
//   L2(x, w) = int_0^D T(x, x_t) J2(x_t, w) dt,
//   J2(y, w) = sum_s beta_s rho_s(y) int_4pi P_s(w . w') [L1(y, w') + G(y, w')] dw',
// where G is the sunlight reflected once by the Lambertian ground seen from y along w'.
// Transmittances are integrated along the actual segments (trapezoid rule).
#pragma once

#include <sunshift/atmosphere/model.h>

namespace sunshift::atmosphere {

struct ReferenceSettings {
    int view_steps = 40;       ///< steps along a view ray for L1
    int sun_steps = 100;       ///< steps of the optical depth towards the sun
    int outer_steps = 24;      ///< steps along the view ray for L2
    int theta_steps = 16;      ///< incident directions: theta_steps x 2 theta_steps
};

/// Band spectra of L1 and L2 (W m^-2 sr^-1 nm^-1) seen from radius r (on the z axis) along
/// unit `view`, sun along unit `sun`. Rays below the horizon stop at the ground.
void reference_radiance(const AtmosphereModel& m, double r, const std::array<double, 3>& view,
                        const std::array<double, 3>& sun, const ReferenceSettings& rs,
                        SpectrumD& single, SpectrumD& twice);

}  // namespace sunshift::atmosphere
