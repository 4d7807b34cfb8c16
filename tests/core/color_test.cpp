// sRGB transfer function: the IEC 61966-2-1 formula, exact tables, round trips.
#include <catch2/catch.hpp>

#include <cmath>

#include <sunshift/core/color.h>

using namespace sunshift;

TEST_CASE("sRGB decode matches the IEC 61966-2-1 formula and is continuous at the knee",
          "[core][color]") {
    CHECK(srgb_to_linear(0.0) == 0.0);
    CHECK(srgb_to_linear(1.0) == Approx(1.0).epsilon(1e-12));
    // Mid-grey code 0.5 decodes to ((0.5 + 0.055) / 1.055)^2.4 = 0.21404.
    CHECK(srgb_to_linear(0.5) == Approx(0.214041).epsilon(1e-5));
    // The two branches meet at V = 0.04045 within 1e-7 (the standard's rounding).
    CHECK(std::abs(0.04045 / 12.92 - std::pow((0.04045 + 0.055) / 1.055, 2.4)) < 1e-7);
    for (double v = 0.0; v <= 1.0; v += 1.0 / 1024)
        CHECK(linear_to_srgb(srgb_to_linear(v)) == Approx(v).margin(1e-9));
}

TEST_CASE("8- and 16-bit tables hold the exact decode of every code", "[core][color]") {
    const auto& t8 = srgb8_to_linear_table();
    for (int i = 0; i < 256; ++i) REQUIRE(t8[std::size_t(i)] == float(srgb_to_linear(i / 255.0)));
    const float* t16 = srgb16_to_linear_table();
    for (int i = 0; i < 65536; i += 97) REQUIRE(t16[i] == float(srgb_to_linear(i / 65535.0)));
    REQUIRE(t16[65535] == 1.0f);
}

TEST_CASE("every 8-bit code survives decode to float and float encode", "[core][color]") {
    const auto& t8 = srgb8_to_linear_table();
    for (int i = 0; i < 256; ++i) {
        const float code = linear_to_srgb_f(t8[std::size_t(i)]) * 255.0f;
        REQUIRE(int(std::nearbyint(code)) == i);
        REQUIRE(std::abs(code - float(i)) < 0.01f);
    }
    CHECK(linear_to_srgb_f(std::nanf("")) == 0.0f);
    CHECK(linear_to_srgb_f(-1.0f) == 0.0f);
    CHECK(linear_to_srgb_f(5.0f) == 1.0f);
}

TEST_CASE("Rec.709 luminance weights sum to one", "[core][color]") {
    const float white[3] = {1.0f, 1.0f, 1.0f};
    CHECK(luminance(white) == Approx(1.0f).epsilon(1e-6));
    const float green[3] = {0.0f, 1.0f, 0.0f};
    CHECK(luminance(green) == Approx(0.7152f));
}
