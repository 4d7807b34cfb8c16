// Fast single-precision log2 / exp2 / pow for per-pixel colour work (Hunt-effect powers run
// three times a pixel; libm's powf was 8 % of a frame).
//
// log2: x = m 2^e with m in [sqrt(1/2), sqrt(2)); ln m = 2 atanh(z), z = (m - 1) / (m + 1),
// |z| <= 0.1716, by the odd series 2 (z + z^3/3 + z^5/5 + z^7/7): the first omitted term is
// 2 z^9 / 9 < 3.2e-8. exp2: y = n + f with n = round(y), |f| <= 1/2, 2^f = e^(f ln 2) by
// its Taylor series to degree 6 (omitted term < (0.347)^7 / 5040 = 1.2e-7), times 2^n put
// into the exponent bits. Both are pure functions of their argument (bit-identical on every
// thread); relative error of fast_pow is below 2e-6 over the colour range (tests/core; float
// rounding of log2 for large x dominates), far under an 8-bit output step.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace sunshift {

/// log2(x) for finite x > 0 (no denormals: x >= 2^-126).
inline float fast_log2(float x) {
    // Branch-free (selects only), so loops over arrays of it vectorise.
    std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
    const int e0 = int((bits >> 23) & 0xff) - 127;
    bits = (bits & 0x007fffffu) | 0x3f800000u;  // m in [1, 2)
    const float m1 = std::bit_cast<float>(bits);
    const bool high = m1 > 1.41421356f;
    const float m = high ? 0.5f * m1 : m1;
    const int e = high ? e0 + 1 : e0;
    const float z = (m - 1.0f) / (m + 1.0f), z2 = z * z;
    const float ln_m = 2.0f * z * (1.0f + z2 * (1.0f / 3.0f + z2 * (1.0f / 5.0f + z2 * (1.0f / 7.0f))));
    return float(e) + ln_m * 1.44269504f;
}

/// 2^y for y in [-126, 127] (clamped there).
inline float fast_exp2(float y) {
    y = y < -126.0f ? -126.0f : (y > 127.0f ? 127.0f : y);  // (no libm calls)
    const int n = int(y + 128.5f) - 128;  // round to nearest: the sum is positive, so int() floors
    const float f = (y - float(n)) * 0.693147181f;  // in [-0.347, 0.347]
    const float p =
        1.0f + f * (1.0f + f * (0.5f + f * (1.0f / 6 + f * (1.0f / 24 + f * (1.0f / 120 + f * (1.0f / 720))))));
    const std::uint32_t scale = std::uint32_t(n + 127) << 23;
    return p * std::bit_cast<float>(scale);
}

/// x^s for x >= 0 and finite s (x <= 2^-126 counts as 0: 0^0 = 1, else 0).
inline float fast_pow(float x, float s) {
    const bool tiny = !(x >= 1.17549435e-38f);
    const float r = fast_exp2(s * fast_log2(tiny ? 1.0f : x));
    return tiny ? (s == 0.0f ? 1.0f : 0.0f) : r;
}

}  // namespace sunshift
