// Internal: linear [0, 1] RGB rows to 8-bit sRGB BGR (the display's byte order), through a
// table over [0, 1] in 1/16384 steps: finer than the curve's steepest 8-bit step near black
// (slope 12.92: 1/3300 linear per code value).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <sunshift/core/color.h>

namespace sunshift::edit {

inline const std::array<std::uint8_t, 16385>& srgb8_table() {
    static const std::array<std::uint8_t, 16385> table = [] {
        std::array<std::uint8_t, 16385> t{};
        for (int i = 0; i <= 16384; ++i)
            t[std::size_t(i)] = std::uint8_t(std::lround(255.0 * linear_to_srgb(double(i) / 16384.0)));
        return t;
    }();
    return table;
}

/// `n` RGB pixels (3 n floats) into 3 n bytes B, G, R.
inline void srgb8_row(const float* rgb, int n, std::uint8_t* bgr) {
    const auto& table = srgb8_table();
    for (int x = 0; x < n; ++x)
        for (int c = 0; c < 3; ++c) {
            const float v = std::clamp(rgb[3 * x + c], 0.0f, 1.0f);
            bgr[3 * x + 2 - c] = table[std::size_t(v * 16384.0f + 0.5f)];
        }
}

}  // namespace sunshift::edit
