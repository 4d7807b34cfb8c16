// Goldens of `sunshift sky`-style lat-long HDRIs at noon, golden hour, sunset and civil
// twilight, from the small test LUTs, at a fixed exposure per case (so a change in absolute
// brightness fails too), as undithered 8-bit sRGB PNG.
#include <catch2/catch.hpp>

#include <sunshift/atmosphere/render.h>
#include <sunshift/io/image_io.h>
#include <sunshift/post/exposure.h>

#include "atmosphere/atmosphere_fixture.h"
#include "support/image_compare.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::atmosphere;

TEST_CASE("golden: equirect sky at 60, 10, 0 and -4 degrees sun elevation", "[atmosphere][golden]") {
    const Sky sky(test::small_luts(4));
    const struct { double elevation; double ev; const char* name; } cases[] = {
        {60.0, -13.0, "sun_60.png"}, {10.0, -12.0, "sun_10.png"},
        {0.0, -10.0, "sun_0.png"},   {-4.0, -6.0, "sun_minus4.png"}};
    const auto dir = test::output_dir("sky_equirect");
    for (const auto& c : cases) {
        INFO(c.name);
        SkyRenderSettings s;
        s.width = 256;
        s.height = 128;
        s.sun_elevation_deg = c.elevation;
        s.sun_azimuth_deg = 0.0;
        s.sun_size_scale = 3.0;
        ImageF img;
        REQUIRE(render_sky(img, sky, s, ExecContext(ExecSettings{2, 64, 0})).is_ok());
        post::scale_exposure(img, c.ev);
        io::WriteSettings ws;
        ws.dither = false;
        const auto out = dir / c.name;
        REQUIRE(io::write_image(out.string(), img, nullptr, ws).is_ok());
        const auto outcome = test::compare_with_golden("sky_equirect", c.name, out);
        INFO(outcome.report);
        CHECK(outcome.passed);
    }
}
