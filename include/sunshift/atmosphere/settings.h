// AtmosphereSettings: the physical atmosphere sunshift renders, with Earth defaults equal to
// Bruneton's 2017 demo (bottom of the atmosphere at sea level), and the LUT sizes.
//
// Units are SI unless a name says otherwise: lengths in metres, coefficients per metre,
// angles in radians, wavelengths in nanometres. The model (Bruneton & Neyret 2008; Bruneton
// 2017) has two scattering species with exponential density profiles, air molecules
// (Rayleigh) and aerosols (Mie), and an absorbing ozone layer with a tent profile.
#pragma once

#include <cstdint>
#include <string>

#include <sunshift/core/status.h>

namespace sunshift::atmosphere {

struct AtmosphereSettings {
    // Geometry.
    double bottom_radius_m = 6360e3;  ///< planet radius, (1e3, 1e8)
    double top_radius_m = 6420e3;     ///< top of the atmosphere, > bottom + 1 km

    // Air molecules: scattering beta_R(lambda) = rayleigh_k * lambda_um^-4 at sea level,
    // density exp(-h / rayleigh_scale_height_m).
    double rayleigh_k = 1.24062e-6;           ///< per metre, lambda in micrometres
    double rayleigh_scale_height_m = 8000.0;  ///< [100, 1e9] (huge = uniform, for tests)

    // Aerosols, Angstrom law: extinction beta_M(lambda) = mie_angstrom_beta /
    // mie_scale_height_m * lambda_um^-mie_angstrom_alpha (4.44e-6 per m at sea level by
    // default), scattering = single-scattering albedo * extinction.
    double mie_angstrom_alpha = 0.0;
    double mie_angstrom_beta = 5.328e-3;
    double mie_scale_height_m = 1200.0;       ///< [10, 1e9]
    double mie_single_scattering_albedo = 0.9;  ///< [0, 1]
    double mie_phase_g = 0.8;                 ///< Cornette-Shanks asymmetry, (-1, 1)
    /// Haze: multiplies the aerosol density (1 = the clear default, 3-5 = hazy). [0, 50]
    double mie_density_scale = 1.0;

    // Ozone: absorption cross-sections at 233 K, tent density 0 at 10 km, 1 at 25 km,
    // 0 at 40 km, scaled to a column of ozone_dobson Dobson units.
    bool ozone = true;
    double ozone_dobson = 300.0;  ///< [0, 1000]

    double ground_albedo = 0.1;  ///< Lambertian, [0, 1]
    /// Use the ASTM G-173 extraterrestrial solar spectrum (else a flat 1.5 W/m2/nm).
    bool solar_spectrum = true;
    double sun_angular_radius_rad = 0.004675;  ///< 0.268 degrees
    /// Largest sun zenith angle the LUTs cover (102 degrees = civil twilight + margin).
    double max_sun_zenith_deg = 102.0;  ///< [90, 120]

    /// Scattering orders precomputed (1 = single scattering only). [1, 10]
    int scattering_orders = 4;

    // LUT sizes (Bruneton's defaults).
    int transmittance_width = 256;  ///< mu
    int transmittance_height = 64;  ///< r
    int scattering_r = 32;
    int scattering_mu = 128;        ///< even: half for rays hitting the ground
    int scattering_mu_s = 32;
    int scattering_nu = 8;
    int irradiance_width = 64;      ///< mu_s
    int irradiance_height = 16;     ///< r
};

Status validate(const AtmosphereSettings& s);

/// JSON text of every field (keys as the field names).
std::string to_json(const AtmosphereSettings& s);
/// Parse JSON; missing keys keep their defaults, unknown keys are an error.
Status from_json(const std::string& text, AtmosphereSettings& out);

/// A 64-bit hash of every field (and the LUT format version): the cache key.
std::uint64_t settings_hash(const AtmosphereSettings& s);

}  // namespace sunshift::atmosphere
