// Our sky against Bruneton's own reference model (47 wavelengths, double precision, 4 orders)
// at his demo parameters: tests/data/bruneton_reference (how it was made is in its README).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <sunshift/atmosphere/sky.h>

#include "atmosphere/atmosphere_fixture.h"

using namespace sunshift;
using namespace sunshift::atmosphere;

namespace {

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::size_t(q * double(v.size() - 1) + 0.5)];
}

}  // namespace

TEST_CASE("sky luminance and chromaticity match Bruneton's reference model", "[atmosphere][reference]") {
    std::ifstream in(std::string(SUNSHIFT_TEST_SOURCE_DIR) + "/data/bruneton_reference/sky_luminance.txt");
    REQUIRE(in.good());
    const AtmosphereLuts& luts = test::default_luts();
    const Sky sky(luts);
    const double rb = luts.model.bottom_radius;
    const glm::dvec3 camera(0.0, 0.0, rb + 10.0);
    std::vector<double> lum, rg, bg;
    std::string line;
    int rows = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream f(line);
        double sz, vz, az, r, g, b;
        REQUIRE(bool(f >> sz >> vz >> az >> r >> g >> b));
        ++rows;
        if (sz > 85.0) continue;  // the acceptance range
        const double s = sz * M_PI / 180.0, t = vz * M_PI / 180.0, a = az * M_PI / 180.0;
        const glm::dvec3 sun(std::sin(s), 0.0, std::cos(s));
        const glm::dvec3 view(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
        const Rgb o = sky.sky_radiance(camera, view, sun);
        const double ref_l = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        const double our_l = 0.2126 * o.x + 0.7152 * o.y + 0.0722 * o.z;
        lum.push_back(std::fabs(our_l / ref_l - 1.0));
        rg.push_back(std::fabs((o.x / o.y) / (r / g) - 1.0));
        bg.push_back(std::fabs((o.z / o.y) / (b / g) - 1.0));
    }
    REQUIRE(rows == 9 * 248);
    REQUIRE(lum.size() == 7 * 248);
    const double lum_med = quantile(lum, 0.5), lum_p95 = quantile(lum, 0.95);
    const double rg_med = quantile(rg, 0.5), bg_med = quantile(bg, 0.5);
    INFO("luminance median " << 100 * lum_med << " %, p95 " << 100 * lum_p95 << " %; R/G median "
                             << 100 * rg_med << " %, B/G median " << 100 * bg_med << " %");
    // The acceptance bounds.
    CHECK(lum_med <= 0.02);
    CHECK(lum_p95 <= 0.08);
    CHECK(rg_med <= 0.03);
    CHECK(bg_med <= 0.03);
    // What we reach (measured 0.12 % / 0.21 % / 0.47 % / 1.27 %): a regression shows here first.
    CHECK(lum_p95 <= 0.01);
    CHECK(std::max(rg_med, bg_med) <= 0.02);
}
