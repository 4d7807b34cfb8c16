// AtmosphereLuts: Bruneton's precomputed tables, computed on the CPU with TBB.
//
// Tables (Bruneton 2017 parameterisation, sizes from AtmosphereSettings):
//  - transmittance to the top of the atmosphere T(r, mu), per band (16 bands, spectrum.h);
//  - scattering S(r, mu, mu_s, nu): single Rayleigh plus all multiple-scattering orders
//    divided by the Rayleigh phase function, as linear Rec.709 RGB in absolute units
//    (radiance, cd/m^2 per unit phase function);
//  - single Mie scattering, RGB, kept separately so the Mie phase function is applied at
//    render time with full angular resolution;
//  - indirect (sky) irradiance on a horizontal surface E(r, mu_s), RGB (lux), orders >= 1
//    of scattered light only (direct sunlight is computed from the transmittance).
// The spectral precompute integrates 16 bands and converts to RGB at the end (spectrum.h),
// so sunsets get the hue of the full spectrum, as Bruneton's "precomputed luminance" mode.
#pragma once

#include <functional>
#include <vector>

#include <sunshift/atmosphere/model.h>
#include <sunshift/atmosphere/settings.h>
#include <sunshift/core/allocator.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>

namespace sunshift::atmosphere {

struct AtmosphereLuts {
    AtmosphereSettings settings;
    AtmosphereModel model;
    /// [r][mu][band], transmittance_height x transmittance_width x kBands
    LargeFloatVector transmittance;
    /// [r][mu][mu_s][nu][rgb]
    LargeFloatVector scattering;
    LargeFloatVector single_mie;
    /// [r][mu_s][rgb]
    LargeFloatVector irradiance;

    std::size_t scattering_texels() const {
        return std::size_t(settings.scattering_r) * settings.scattering_mu *
               settings.scattering_mu_s * settings.scattering_nu;
    }
};

/// Progress of a long computation: fraction done in [0, 1] and the step's name.
using ProgressFn = std::function<void(double fraction, const char* step)>;

/// Precompute every table for `settings` (validated). Deterministic: the same bits for any
/// thread count. `progress` (may be empty) is called from the calling thread between steps.
Status build_luts(AtmosphereLuts& out, const AtmosphereSettings& settings, const ExecContext& ctx,
                  const ProgressFn& progress = {});

}  // namespace sunshift::atmosphere
