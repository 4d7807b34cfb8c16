// Per-band coefficients of the atmosphere (Bruneton 2017 demo parameterisation).
#include <sunshift/atmosphere/model.h>

#include "spectral_data.h"

namespace sunshift::atmosphere {

AtmosphereModel make_model(const AtmosphereSettings& s) {
    AtmosphereModel m;
    m.bottom_radius = s.bottom_radius_m;
    m.top_radius = s.top_radius_m;
    m.rayleigh_scale_height = s.rayleigh_scale_height_m;
    m.mie_scale_height = s.mie_scale_height_m;
    m.mie_g = s.mie_phase_g;
    m.ground_albedo = s.ground_albedo;
    m.sun_angular_radius = s.sun_angular_radius_rad;
    m.mu_s_min = std::cos(s.max_sun_zenith_deg * kPi / 180.0);

    // Peak ozone number density (m^-3) giving `ozone_dobson` DU over the tent profile, whose
    // integral is 15 km: n = DU * 2.687e20 molecules/m^2 / 15000 m.
    constexpr double kDobsonUnit = 2.687e20;
    const double ozone_peak = s.ozone_dobson * kDobsonUnit / 15000.0;
    const Spectrum solar = detail::solar_irradiance_bands();
    const Spectrum ozone = detail::ozone_cross_section_bands();
    for (int k = 0; k < kBands; ++k) {
        const std::size_t i = std::size_t(k);
        const double lambda_um = band_centre_nm(k) * 1e-3;
        m.solar_irradiance[i] = s.solar_spectrum ? double(solar[i]) : 1.5;
        m.rayleigh_scattering[i] = s.rayleigh_k * std::pow(lambda_um, -4.0);
        const double mie = s.mie_angstrom_beta / s.mie_scale_height_m *
                           std::pow(lambda_um, -s.mie_angstrom_alpha) * s.mie_density_scale;
        m.mie_extinction[i] = mie;
        m.mie_scattering[i] = mie * s.mie_single_scattering_albedo;
        m.absorption_extinction[i] = s.ozone ? ozone_peak * double(ozone[i]) : 0.0;
    }
    return m;
}

}  // namespace sunshift::atmosphere
