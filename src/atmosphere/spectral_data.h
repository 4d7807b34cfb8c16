// Measured spectra the atmosphere model is built from, on 10 nm bins 360-830 nm.
#pragma once

#include <sunshift/atmosphere/spectrum.h>

namespace sunshift::atmosphere::detail {

/// ASTM G-173 extraterrestrial solar spectral irradiance, W m^-2 nm^-1, averaged over each
/// of the 16 bands.
Spectrum solar_irradiance_bands();
/// Ozone absorption cross-section at 233 K, m^2 per molecule, averaged over each band.
Spectrum ozone_cross_section_bands();

}  // namespace sunshift::atmosphere::detail
