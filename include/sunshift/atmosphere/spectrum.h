// Spectral sampling: 16 bands of 30 nm covering 360-840 nm, and their conversion to linear
// Rec.709 (CIE 1931 2-degree observer).
//
// A band value is the band average of a spectral quantity (radiance in W m^-2 sr^-1 nm^-1,
// irradiance in W m^-2 nm^-1, or a dimensionless transmittance). Colour is
//     XYZ = 683 lm/W * sum_k L_k * integral over band k of (xbar, ybar, zbar)(lambda) dlambda,
// so Y is luminance in cd/m^2 for a radiance, then RGB = M_XYZ->709 XYZ (D65 white), with
// 0.2126 R + 0.7152 G + 0.0722 B = Y. The colour-matching functions are the multi-lobe
// Gaussian fit of Wyman, Sloan & Shirley 2013 (JCGT 2(2)), within about 1 % of the CIE tables.
#pragma once

#include <array>

namespace sunshift::atmosphere {

inline constexpr int kBands = 16;
inline constexpr double kBandWidthNm = 30.0;
inline constexpr double kFirstBandStartNm = 360.0;
/// Centre wavelength of band k: 375, 405, ..., 825 nm.
constexpr double band_centre_nm(int k) { return kFirstBandStartNm + kBandWidthNm * (k + 0.5); }

/// Bands whose centres stand in for R, G and B where only three channels are kept
/// (transmittance applied to an RGB photo): 675, 555 and 435 nm.
inline constexpr int kBandR = 10;
inline constexpr int kBandG = 6;
inline constexpr int kBandB = 2;

using Spectrum = std::array<float, kBands>;

/// CIE 1931 2-degree colour-matching functions (Wyman et al. 2013 fit) at `lambda_nm`.
std::array<double, 3> cie_xyz_bar(double lambda_nm);

/// Per-band weights W such that RGB = W * L for a band spectrum L of radiance (result in
/// cd/m^2-scaled linear Rec.709, i.e. includes 683 lm/W and the band integral).
const std::array<std::array<double, kBands>, 3>& spectrum_to_rgb_weights();

/// RGB of a band spectrum (see the file comment).
std::array<double, 3> spectrum_to_rgb(const Spectrum& s);
std::array<double, 3> spectrum_to_xyz(const Spectrum& s);

}  // namespace sunshift::atmosphere
