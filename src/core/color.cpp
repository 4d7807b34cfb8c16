// sRGB decode tables and float transfer functions.
#include <sunshift/core/color.h>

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

}  // namespace sunshift
