// The per-frame sky-view table against evaluating the LUTs at every pixel.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/render.h>

#include "atmosphere/atmosphere_fixture.h"

using namespace sunshift;
using namespace sunshift::atmosphere;

TEST_CASE("sky-view table matches per-pixel LUT evaluation", "[atmosphere][sky-view]") {
    // A 320 x 240 pinhole frame (vfov 80, pitch 10, looking 25 deg off the sun's azimuth),
    // rendered exactly and through the table; relative luminance error per pixel, leaving
    // out the sun disc and the 0.3 deg around the horizon (a real sky/ground edge that
    // bilinear interpolation blurs differently). Bounds: median < 0.1 %, 99th percentile
    // < 0.5 % (measured with the 128 x 128 table: median 0.02 %, p99 0.23 %, max 0.6 %).
    const Sky sky(test::small_luts(4));
    for (double elevation : {45.0, 8.0, 1.0, -4.0}) {
        INFO("sun elevation " << elevation);
        SkyRenderSettings s;
        s.width = 320;
        s.height = 240;
        s.projection = Projection::pinhole;
        s.camera.pitch_deg = 10.0;
        s.camera.yaw_deg = 25.0;
        s.sun_elevation_deg = elevation;
        s.sun_disk = false;
        s.altitude_m = 200.0;
        ImageF fast, exact;
        REQUIRE(render_sky(fast, sky, s).is_ok());
        s.exact = true;
        REQUIRE(render_sky(exact, sky, s).is_ok());
        const PinholeCamera cam(s.camera, s.width, s.height);
        const double r = sky.luts().model.bottom_radius + s.altitude_m;
        const double horizon_el = -std::acos(sky.luts().model.bottom_radius / r) * 180.0 / kPi;
        std::vector<double> errors;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                const glm::dvec3 v = cam.direction(x + 0.5, y + 0.5);
                const double el = std::asin(v.z) * 180.0 / kPi;
                if (std::abs(el - horizon_el) < 0.3) continue;
                auto lum = [&](const ImageF& img) {
                    const float* p = img.pixel(x, y);
                    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
                };
                const double e = lum(exact);
                errors.push_back(std::abs(lum(fast) - e) / std::max(e, 1e-9));
            }
        std::sort(errors.begin(), errors.end());
        const double median = errors[errors.size() / 2];
        const double p99 = errors[errors.size() * 99 / 100];
        INFO("median " << median << ", p99 " << p99 << ", max " << errors.back());
        CHECK(median < 0.001);
        CHECK(p99 < 0.005);
    }
}
