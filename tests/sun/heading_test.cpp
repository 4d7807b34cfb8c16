// The camera's heading from the photo's sun: a synthetic photo taken with a known heading at a
// known time and place gives that heading back; the EXIF time with its offset.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <sunshift/core/camera.h>
#include <sunshift/sun/heading.h>

using namespace sunshift;
using Catch::Matchers::WithinAbs;

TEST_CASE("heading calibration: a photo with a known heading and time gives its heading back", "[sun][heading]") {
    sun::Observer place;
    place.latitude_deg = 43.35;   // a summit in the Basque mountains
    place.longitude_deg = -2.25;
    place.elevation_m = 1500;
    sun::CivilTime when;
    REQUIRE(sun::parse_exif_time("2026:06:21 20:45:00", "+02:00", when).is_ok());
    sun::SolarPosition truth;
    REQUIRE(sun::solar_position(when, place, std::numeric_limits<double>::quiet_NaN(), 0.0, truth).is_ok());
    REQUIRE(truth.elevation_deg > 0.0);
    for (double heading : {truth.azimuth_deg - 10.0, truth.azimuth_deg + 25.0, 301.5}) {
        for (double pitch : {-5.0, 4.0}) {
            // The synthetic photo: its camera looks along `heading` with this pitch and a 1.5 deg
            // roll; the sun is where that camera sees SPA's sun.
            analysis::Scene sc;
            sc.width = 1200;
            sc.height = 800;
            sc.camera.vfov_deg = 55.0;
            sc.camera.pitch_deg = pitch;
            sc.camera.roll_deg = 1.5;
            CameraSettings cs;
            cs.vfov_deg = sc.camera.vfov_deg;
            cs.pitch_deg = pitch;
            cs.roll_deg = 1.5;
            const PinholeCamera cam(cs, sc.width, sc.height);
            double px = 0, py = 0;
            if (!cam.project(direction_from_az_el(truth.azimuth_deg - heading, truth.elevation_deg), px, py)) continue;
            sc.sun.present = true;
            sc.sun.x = px;
            sc.sun.y = py;
            double found = 0;
            REQUIRE(sun::calibrate_heading(sc, when, place, found).is_ok());
            const double want = std::fmod(heading + 720.0, 360.0);
            INFO("heading " << want << " pitch " << pitch << ": found " << found);
            CHECK_THAT(found, WithinAbs(want, 1e-6));
        }
    }
    analysis::Scene none;
    none.width = 100;
    none.height = 100;
    double h = 0;
    CHECK(sun::calibrate_heading(none, when, place, h).code() == StatusCode::bad_input);
    sun::CivilTime t;
    CHECK(!sun::parse_exif_time("2026-06-21 20:45:00", "+02:00", t).is_ok());
    CHECK(!sun::parse_exif_time("2026:06:21 20:45:00", "", t).is_ok());  // EXIF alone has no zone
}
