// QuadraticFit3: exact recovery of a quadratic surface (closed form), weights, and a
// degenerate sample set.
#include <catch2/catch.hpp>

#include <sunshift/core/quadratic_fit.h>

using namespace sunshift;

namespace {
double surface(int ch, double u, double v) {
    const double a[3][6] = {{0.3, 0.1, -0.2, 0.05, 0.02, -0.07},
                            {0.5, -0.3, 0.4, 0.0, -0.1, 0.2},
                            {0.9, 0.0, 0.0, -0.4, 0.3, 0.1}};
    double b[6];
    QuadraticFit3::basis(u, v, b);
    double s = 0.0;
    for (int i = 0; i < 6; ++i) s += a[ch][i] * b[i];
    return s;
}
}  // namespace

TEST_CASE("quadratic fit recovers a quadratic surface in three channels", "[core]") {
    QuadraticFit3 fit;
    for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 11; ++i) {
            const double u = -1.0 + 0.2 * i, v = -0.8 + 0.2 * j;
            const float c[3] = {float(surface(0, u, v)), float(surface(1, u, v)), float(surface(2, u, v))};
            fit.add(u, v, c);
        }
    CHECK(fit.weight() == Approx(99.0));
    REQUIRE(fit.solve());
    for (double u : {-0.9, 0.0, 0.37})
        for (double v : {-0.5, 0.25}) {
            double m[3];
            fit.eval(u, v, m);
            for (int ch = 0; ch < 3; ++ch) CHECK(m[ch] == Approx(surface(ch, u, v)).margin(1e-6));
        }
}

TEST_CASE("quadratic fit: weights pull the fit, and an empty or degenerate fit fails cleanly", "[core]") {
    // Two values at each of 3 x 3 places, weighted 1 : 3: the weighted mean everywhere.
    QuadraticFit3 fit;
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    for (int i = 0; i < 9; ++i) {
        const double u = i % 3 - 1.0, v = i / 3 - 1.0;
        fit.add(u, v, lo, 1.0);
        fit.add(u, v, hi, 3.0);
    }
    REQUIRE(fit.solve());
    double m[3];
    fit.eval(0.0, 0.0, m);
    CHECK(m[1] == Approx(0.75).margin(1e-6));

    QuadraticFit3 empty;
    CHECK_FALSE(empty.solve());
    CHECK_FALSE(empty.solved());
    // All samples at one point: the ridge keeps the system solvable and the fit exact there.
    QuadraticFit3 point;
    for (int i = 0; i < 10; ++i) point.add(0.3, 0.3, hi);
    REQUIRE(point.solve());
    point.eval(0.3, 0.3, m);
    CHECK(m[0] == Approx(1.0).margin(1e-3));
}
