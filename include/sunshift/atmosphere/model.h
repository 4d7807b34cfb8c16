// AtmosphereModel: the per-band coefficients and the geometry of the atmosphere, derived
// once from AtmosphereSettings, and the closed-form pieces of the model (densities, phase
// functions, ray/sphere distances) shared by the LUT precompute and the double-precision
// reference.
//
// Geometry follows Bruneton 2017: a point is described by its distance r to the planet
// centre, a view direction by mu = cos(view zenith angle), the sun by mu_s = cos(sun zenith
// angle) and nu = cos(view-sun angle).
#pragma once

#include <array>
#include <cmath>

#include <sunshift/atmosphere/settings.h>
#include <sunshift/atmosphere/spectrum.h>

namespace sunshift::atmosphere {

using SpectrumD = std::array<double, kBands>;

struct AtmosphereModel {
    double bottom_radius = 0.0;  ///< m
    double top_radius = 0.0;     ///< m
    SpectrumD solar_irradiance{};     ///< W m^-2 nm^-1 at the top of the atmosphere
    SpectrumD rayleigh_scattering{};  ///< per m at density 1 (sea level)
    SpectrumD mie_scattering{};       ///< per m at density 1
    SpectrumD mie_extinction{};       ///< per m at density 1
    SpectrumD absorption_extinction{};  ///< ozone, per m at density 1 (tent peak)
    double rayleigh_scale_height = 8000.0;  ///< m
    double mie_scale_height = 1200.0;       ///< m
    double mie_g = 0.8;
    double ground_albedo = 0.1;
    double sun_angular_radius = 0.004675;  ///< rad
    double mu_s_min = -0.2;                ///< cos(max sun zenith angle)
};

AtmosphereModel make_model(const AtmosphereSettings& s);

/// Number densities relative to sea level (Rayleigh, Mie) or to the ozone peak at 25 km.
inline double rayleigh_density(const AtmosphereModel& m, double altitude) {
    return std::exp(-altitude / m.rayleigh_scale_height);
}
inline double mie_density(const AtmosphereModel& m, double altitude) {
    return std::exp(-altitude / m.mie_scale_height);
}
/// Tent profile: 0 below 10 km, 1 at 25 km, 0 above 40 km.
inline double ozone_density(double altitude) {
    if (altitude < 10000.0 || altitude > 40000.0) return 0.0;
    return altitude < 25000.0 ? (altitude - 10000.0) / 15000.0 : (40000.0 - altitude) / 15000.0;
}

inline constexpr double kPi = 3.14159265358979323846;

/// Rayleigh phase function 3 / (16 pi) (1 + nu^2), per steradian.
inline double rayleigh_phase(double nu) { return 3.0 / (16.0 * kPi) * (1.0 + nu * nu); }
/// Cornette-Shanks phase function, per steradian:
///     3 / (8 pi) (1 - g^2) / (2 + g^2) (1 + nu^2) / (1 + g^2 - 2 g nu)^(3/2).
inline double mie_phase(double g, double nu) {
    const double k = 3.0 / (8.0 * kPi) * (1.0 - g * g) / (2.0 + g * g);
    const double x = 1.0 + g * g - 2.0 * g * nu;
    return k * (1.0 + nu * nu) / (x * std::sqrt(x));  // x^1.5 without pow()
}

// Plain comparisons rather than std::fmin/fmax: those keep IEEE NaN rules and are library
// calls on the baseline ISA, which showed in the LUT precompute's profile.
inline double max0(double a) { return a > 0.0 ? a : 0.0; }
inline double clamp_cosine(double mu) { return mu < -1.0 ? -1.0 : (mu > 1.0 ? 1.0 : mu); }
inline double safe_sqrt(double a) { return std::sqrt(max0(a)); }
inline double clamp_radius(const AtmosphereModel& m, double r) {
    return r < m.bottom_radius ? m.bottom_radius : (r > m.top_radius ? m.top_radius : r);
}

/// Distance from radius r along mu to the top of the atmosphere (the far intersection):
///     d = -r mu + sqrt(r^2 (mu^2 - 1) + r_top^2).
inline double distance_to_top(const AtmosphereModel& m, double r, double mu) {
    return max0(-r * mu + safe_sqrt(r * r * (mu * mu - 1.0) + m.top_radius * m.top_radius));
}
/// Distance to the ground (near intersection): d = -r mu - sqrt(r^2 (mu^2 - 1) + r_bottom^2).
inline double distance_to_bottom(const AtmosphereModel& m, double r, double mu) {
    return max0(-r * mu - safe_sqrt(r * r * (mu * mu - 1.0) + m.bottom_radius * m.bottom_radius));
}
/// Whether the ray (r, mu) hits the ground: mu < 0 and a real intersection exists.
inline bool ray_hits_ground(const AtmosphereModel& m, double r, double mu) {
    return mu < 0.0 && r * r * (mu * mu - 1.0) + m.bottom_radius * m.bottom_radius >= 0.0;
}
inline double distance_to_boundary(const AtmosphereModel& m, double r, double mu, bool ground) {
    return ground ? distance_to_bottom(m, r, mu) : distance_to_top(m, r, mu);
}

/// Radius, mu and mu_s after travelling d along (r, mu), with the sun at (mu_s, nu):
///     r_d = sqrt(d^2 + 2 r mu d + r^2), mu_d = (r mu + d) / r_d, mu_s_d = (r mu_s + d nu) / r_d.
struct RayPoint {
    double r, mu, mu_s;
};
inline RayPoint advance(const AtmosphereModel& m, double r, double mu, double mu_s, double nu,
                        double d) {
    const double r_d = clamp_radius(m, std::sqrt(d * d + 2.0 * r * mu * d + r * r));
    return {r_d, clamp_cosine((r * mu + d) / r_d), clamp_cosine((r * mu_s + d * nu) / r_d)};
}

}  // namespace sunshift::atmosphere
