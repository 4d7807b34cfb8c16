// Colour encodings: the sRGB transfer function and Rec.709 luminance.
//
// sunshift works in linear Rec.709 (sRGB primaries, D65 white). Display-referred files are
// sRGB-encoded: IEC 61966-2-1 defines the decoding
//     L = V / 12.92                      for V <= 0.04045
//     L = ((V + 0.055) / 1.055)^2.4      otherwise,
// and its inverse for encoding. Luminance of linear Rec.709 is Y = 0.2126 R + 0.7152 G +
// 0.0722 B (ITU-R BT.709).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace sunshift {

inline double srgb_to_linear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
inline double linear_to_srgb(double l) {
    return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}
/// Float versions for per-pixel loops; inputs outside [0, 1] are clamped first.
float srgb_to_linear_f(float v);
float linear_to_srgb_f(float l);

/// Exact decodes of every 8-bit / 16-bit code value (computed once in double).
const std::array<float, 256>& srgb8_to_linear_table();
const float* srgb16_to_linear_table();  ///< 65536 entries

inline constexpr double kLumR = 0.2126;
inline constexpr double kLumG = 0.7152;
inline constexpr double kLumB = 0.0722;

inline float luminance(const float* rgb) {
    return float(kLumR) * rgb[0] + float(kLumG) * rgb[1] + float(kLumB) * rgb[2];
}

/// Reinhard et al. (2001) l-alpha-beta of linear RGB (Ruderman et al. 1998): LMS cone
/// responses by Reinhard's RGB->LMS matrix, their log10, then the decorrelating rotation
/// l = (L+M+S)/sqrt3, alpha = (L+M-2S)/sqrt6, beta = (L-M)/sqrt2. LMS is floored at 1e-6
/// (log of black). lab_to_rgb inverts it exactly up to that floor.
void rgb_to_lab(const double rgb[3], double lab[3]);
void lab_to_rgb(const double lab[3], double rgb[3]);

}  // namespace sunshift
