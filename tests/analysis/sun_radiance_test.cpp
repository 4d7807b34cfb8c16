// The sun of an HDR photo by its radiance (sun_radiance.cpp).
#include <catch2/catch.hpp>

#include <cmath>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/rng.h>

using namespace sunshift;
using namespace sunshift::analysis;

namespace {
// A linear sky of luminance ~0.1 (+-10 % noise) over a ground of 0.03 below row 200, with a
// disc of radius r at (cx, cy) of radiance `peak` and an aureole falling as 1 / d^2.
ImageF hdr_sky(double cx, double cy, double r, double peak) {
    ImageF img(400, 300, 3);
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x) {
            Rng rng(hash_key(5, StageId::test, x, y, 0, 0));
            const double n = 1.0 + 0.2 * (rng.uniform_double() - 0.5);
            const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
            double v = y >= 200 ? 0.03 : 0.1 * n + 0.2 * peak * std::pow(r / std::max(d, r), 2.0) * 0.01;
            if (d <= r) v = peak;
            float* p = img.pixel(x, y);
            p[0] = float(v);
            p[1] = float(v);
            p[2] = float(v * 1.1);
        }
    return img;
}
ImageF sky_above(int row) {
    ImageF m(400, 300, 1, 0.0f);
    for (int y = 0; y < row; ++y)
        for (int x = 0; x < 400; ++x) m.at(x, y, 0) = 1.0f;
    return m;
}
}  // namespace

TEST_CASE("an HDR photo's sun is its radiance peak, far above the sky's median", "[analysis][sun][hdr]") {
    const ImageF sky = sky_above(200);
    SunObservation o;
    ImageF mask;
    // A bright sun (5e4, 5e5 times the sky) and a sun behind thin cloud (60, 600 times).
    for (const double peak : {5.0e4, 60.0}) {
        INFO("peak " << peak);
        REQUIRE(detect_sun_radiance(hdr_sky(250.3, 80.6, 3.0, peak), sky, SunSettings{}, o, mask));
        CHECK(o.present);
        CHECK(o.source == "auto");
        CHECK(o.x == Approx(250.3).margin(0.7));
        CHECK(o.y == Approx(80.6).margin(0.7));
        // The aureole lifts the sky's median above 0.1 a little.
        CHECK(o.radiance_ratio <= 1.1 * peak / 0.1);
        CHECK(o.radiance_ratio >= 0.5 * peak / 0.1);
        CHECK(o.confidence >= 0.5);
        CHECK(o.radius_px >= 2.5);  // the disc (r = 3), at least
        CHECK(o.radius_px < 20.0);
        CHECK(mask.at(250, 80, 0) == 1.0f);
        CHECK(mask.at(250, 150, 0) == 0.0f);
    }
    // Bright haze at 4 times the sky (above display white, far below a sun): no sun, and the
    // radiance has decided it.
    REQUIRE(detect_sun_radiance(hdr_sky(250.0, 80.0, 20.0, 1.6), sky, SunSettings{}, o, mask));
    CHECK(!o.present);
    CHECK(o.source == "none");
    CHECK(o.radiance_ratio == Approx(16.0).epsilon(0.1));
    for (float v : mask.data()) REQUIRE(v == 0.0f);
    // Nothing above display white (an 8-bit photo's linear values): not decided here.
    CHECK(!detect_sun_radiance(hdr_sky(250.0, 80.0, 3.0, 1.0), sky, SunSettings{}, o, mask));
    // The ground's radiance does not count: a glint of 1e4 below the sky line is no sun.
    ImageF glint = hdr_sky(250.0, 80.0, 3.0, 0.1);
    for (int y = 248; y < 252; ++y)
        for (int x = 98; x < 102; ++x)
            for (int c = 0; c < 3; ++c) glint.at(x, y, c) = 1.0e4f;
    CHECK(!detect_sun_radiance(glint, sky, SunSettings{}, o, mask));
}
