// sRGB decode tables and float transfer functions.
#include <sunshift/core/color.h>

#include <sunshift/core/mat3.h>

#include <algorithm>
#include <vector>

namespace sunshift {

float srgb_to_linear_f(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.04045f ? v * (1.0f / 12.92f) : std::pow((v + 0.055f) * (1.0f / 1.055f), 2.4f);
}

float linear_to_srgb_f(float l) {
    // NaN compares false everywhere; route it to 0 explicitly.
    if (!(l > 0.0f)) return 0.0f;
    if (l >= 1.0f) return 1.0f;
    return l <= 0.0031308f ? l * 12.92f : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
}

// The tables are immutable after their thread-safe first initialisation.
const std::array<float, 256>& srgb8_to_linear_table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[std::size_t(i)] = float(srgb_to_linear(i / 255.0));
        return t;
    }();
    return table;
}

const float* srgb16_to_linear_table() {
    static const std::vector<float> table = [] {
        std::vector<float> t(65536);
        for (int i = 0; i < 65536; ++i) t[std::size_t(i)] = float(srgb_to_linear(i / 65535.0));
        return t;
    }();
    return table.data();
}

namespace {
// Reinhard et al. 2001, equation 4 (RGB -> LMS). The inverse is computed from it (their
// printed inverse has 4 digits, which would not round-trip).
constexpr double kRgbToLms[9] = {0.3811, 0.5783, 0.0402, 0.1967, 0.7244,
                                 0.0782, 0.0241, 0.1288, 0.8444};
struct Inverse3 {
    double m[9];
    explicit Inverse3(const double* c) { invert3(c, m); }
};
}  // namespace

void rgb_to_lab(const double rgb[3], double lab[3]) {
    double lms[3];
    for (int i = 0; i < 3; ++i) {
        const double v = kRgbToLms[3 * i] * rgb[0] + kRgbToLms[3 * i + 1] * rgb[1] +
                         kRgbToLms[3 * i + 2] * rgb[2];
        lms[i] = std::log10(std::max(v, 1e-6));
    }
    lab[0] = (lms[0] + lms[1] + lms[2]) / std::sqrt(3.0);
    lab[1] = (lms[0] + lms[1] - 2.0 * lms[2]) / std::sqrt(6.0);
    lab[2] = (lms[0] - lms[1]) / std::sqrt(2.0);
}

void lab_to_rgb(const double lab[3], double rgb[3]) {
    const double a = lab[0] / std::sqrt(3.0), b = lab[1] / std::sqrt(6.0), c = lab[2] / std::sqrt(2.0);
    const double lms[3] = {std::pow(10.0, a + b + c), std::pow(10.0, a + b - c),
                           std::pow(10.0, a - 2.0 * b)};
    static const Inverse3 inv(kRgbToLms);  // constant, built once (thread-safe static init)
    for (int i = 0; i < 3; ++i)
        rgb[i] = inv.m[3 * i] * lms[0] + inv.m[3 * i + 1] * lms[1] + inv.m[3 * i + 2] * lms[2];
}

}  // namespace sunshift
