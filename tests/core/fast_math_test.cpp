// fast_log2 / fast_exp2 / fast_pow against libm in double.
#include <catch2/catch.hpp>

#include <cmath>

#include <sunshift/core/fast_math.h>

using namespace sunshift;

TEST_CASE("fast_pow agrees with pow to 2e-6 over the colour range", "[core][fast_math]") {
    double worst_pow = 0, worst_log = 0, worst_exp = 0;
    // x over 1e-6 .. 1e3 (log-spaced, 20k values), s over [0, 1].
    for (int i = 0; i <= 20000; ++i) {
        const float x = float(std::pow(10.0, -6.0 + 9.0 * i / 20000.0));
        // Absolute error, less the float rounding of a result of that size.
        const double l = std::log2(double(x));
        worst_log = std::max(worst_log, std::fabs(fast_log2(x) - l) - 1.2e-7 * std::fabs(l));
        for (float s : {0.0f, 0.1f, 0.37f, 0.5f, 0.83f, 1.0f}) {
            const double ref = std::pow(double(x), double(s));
            worst_pow = std::max(worst_pow, std::fabs(fast_pow(x, s) - ref) / ref);
        }
    }
    for (int i = 0; i <= 20000; ++i) {
        const float y = float(-60.0 + 120.0 * i / 20000.0);
        const double ref = std::exp2(double(y));
        worst_exp = std::max(worst_exp, std::fabs(fast_exp2(y) - ref) / ref);
    }
    CHECK(worst_log < 3e-7);  // log2 units
    CHECK(worst_exp < 5e-7);
    CHECK(worst_pow < 2e-6);
    // Exact where it must be.
    CHECK(fast_pow(0.0f, 0.5f) == 0.0f);
    CHECK(fast_pow(-1.0f, 0.5f) == 0.0f);
    CHECK(fast_pow(0.0f, 0.0f) == 1.0f);  // as std::pow
    CHECK(fast_exp2(0.0f) == 1.0f);
    CHECK(fast_exp2(3.0f) == 8.0f);
    CHECK(std::fabs(fast_pow(2.0f, 1.0f) - 2.0f) < 1e-6f);
}
