// LUT path against the double-precision direct integration of single + double scattering
// (reference.h), for the same model with 2 scattering orders.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/reference.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/camera.h>

#include "atmosphere/atmosphere_fixture.h"

using namespace sunshift;
using namespace sunshift::atmosphere;

namespace {

struct Errors {
    double median = 0.0, p95 = 0.0, max = 0.0;
};

// Relative luminance errors of the LUT sky (orders = 2) against the reference L1 + L2 over
// `count` view directions (elevation 2-88 deg, relative azimuth 0-180 deg) for each sun.
Errors compare(const AtmosphereLuts& luts, int count, const ReferenceSettings& rs) {
    const Sky sky(luts);
    const double r = luts.model.bottom_radius + 10.0;
    std::vector<double> errors;
    for (double sun_el : {40.0, 8.0}) {
        const glm::dvec3 sun = direction_from_az_el(0.0, sun_el);
        for (int i = 0; i < count; ++i) {
            // A low-discrepancy spread of directions (golden-ratio sequence).
            const double u = std::fmod(0.5 + i * 0.6180339887498949, 1.0);
            const double v = (i + 0.5) / count;
            const glm::dvec3 view = direction_from_az_el(180.0 * u, 2.0 + 86.0 * v);
            SpectrumD l1, l2;
            reference_radiance(luts.model, r, {view.x, view.y, view.z}, {sun.x, sun.y, sun.z}, rs, l1, l2);
            Spectrum total;
            for (int k = 0; k < kBands; ++k)
                total[std::size_t(k)] = float(l1[std::size_t(k)] + l2[std::size_t(k)]);
            const auto ref = spectrum_to_rgb(total);
            const double y_ref = 0.2126 * ref[0] + 0.7152 * ref[1] + 0.0722 * ref[2];
            const Rgb lut = sky.sky_radiance(glm::dvec3(0, 0, r), view, sun);
            const double y_lut = 0.2126 * lut.x + 0.7152 * lut.y + 0.0722 * lut.z;
            errors.push_back(std::abs(y_lut - y_ref) / y_ref);
        }
    }
    std::sort(errors.begin(), errors.end());
    return {errors[errors.size() / 2], errors[errors.size() * 95 / 100], errors.back()};
}

}  // namespace

TEST_CASE("LUT sky (2 orders) matches double-precision double scattering", "[atmosphere][reference]") {
    // 2 x 4 directions with a reduced reference quadrature, against the reduced test LUTs.
    // Bounds: median 3 %, max 8 % (measured: median 1.0 %, max 5.0 %).
    ReferenceSettings rs;
    rs.view_steps = 30;
    rs.sun_steps = 60;
    rs.outer_steps = 16;
    rs.theta_steps = 12;
    const Errors e = compare(test::small_luts(2), 4, rs);
    INFO("median " << e.median << ", p95 " << e.p95 << ", max " << e.max);
    CHECK(e.median < 0.03);
    CHECK(e.max < 0.08);
}

TEST_CASE("LUT sky (default sizes, 2 orders) vs reference at 2 x 100 directions",
          "[.][slow][atmosphere][reference]") {
    // Run by hand: sunshift_tests "[slow]" -s. Reports median / p95 / max relative error.
    AtmosphereSettings s;
    s.scattering_orders = 2;
    AtmosphereLuts luts;
    REQUIRE(build_luts(luts, s, ExecContext()).is_ok());
    const Errors e = compare(luts, 100, ReferenceSettings{});
    WARN("default LUTs vs reference: median " << e.median << ", p95 " << e.p95 << ", max " << e.max);
    CHECK(e.median < 0.02);
    CHECK(e.p95 < 0.08);
}
