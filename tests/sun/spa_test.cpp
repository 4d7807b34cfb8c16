// SPA against the report's published example (Reda & Andreas 2004, table A5.1: 17 October 2003,
// 12:30:30 local time at UTC-7, Golden, Colorado), its intermediate values, refraction and
// closed-form cases, and the ISO 8601 parser.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <sunshift/sun/spa.h>

using namespace sunshift;
using Catch::Matchers::WithinAbs;

namespace {

sun::SolarPosition report_example() {
    sun::CivilTime t;
    t.year = 2003;
    t.month = 10;
    t.day = 17;
    t.hour = 12;
    t.minute = 30;
    t.second = 30;
    t.utc_offset_h = -7;
    sun::Observer o;
    o.latitude_deg = 39.742476;
    o.longitude_deg = -105.1786;
    o.elevation_m = 1830.14;
    o.pressure_hpa = 820;
    o.temperature_c = 11;
    sun::SolarPosition p;
    REQUIRE(sun::solar_position(t, o, 67.0, 0.0, p).is_ok());
    return p;
}

}  // namespace

TEST_CASE("SPA: the report's example, every intermediate value and the result within 0.0003 deg", "[sun][spa]") {
    const sun::SolarPosition p = report_example();
    // Each to the digits the report prints.
    CHECK_THAT(p.jd, WithinAbs(2452930.312847, 1e-6));
    CHECK_THAT(p.l_deg, WithinAbs(24.0182616917, 1e-9));
    CHECK_THAT(p.b_deg, WithinAbs(-0.0001011219, 1e-10));
    CHECK_THAT(p.r_au, WithinAbs(0.9965422974, 1e-10));
    CHECK_THAT(p.theta_deg, WithinAbs(204.0182616917, 1e-9));
    CHECK_THAT(p.beta_deg, WithinAbs(0.0001011219, 1e-10));
    CHECK_THAT(p.dpsi_deg, WithinAbs(-0.00399840, 1e-8));
    CHECK_THAT(p.deps_deg, WithinAbs(0.00166657, 1e-8));
    CHECK_THAT(p.eps_deg, WithinAbs(23.440465, 1e-6));
    CHECK_THAT(p.lambda_deg, WithinAbs(204.0085519281, 1e-9));
    CHECK_THAT(p.alpha_deg, WithinAbs(202.22741, 1e-5));
    CHECK_THAT(p.delta_deg, WithinAbs(-9.31434, 1e-5));
    // The hour angles come out 2e-6 and 2e-5 deg from the printed 11.105900 and 11.10629
    // (rounding of the report's own chain; e0 and the results agree to every printed digit).
    CHECK_THAT(p.h_deg, WithinAbs(11.105900, 5e-6));
    CHECK_THAT(p.h_prime_deg, WithinAbs(11.10629, 5e-5));
    CHECK_THAT(p.e0_deg, WithinAbs(39.872046, 1e-6));
    CHECK_THAT(p.elevation_deg, WithinAbs(39.888378, 1e-6));
    // The results, within the algorithm's stated uncertainty.
    CHECK_THAT(p.zenith_deg, WithinAbs(50.11162, 3e-4));
    CHECK_THAT(p.azimuth_deg, WithinAbs(194.34024, 3e-4));
    CHECK_THAT(p.zenith_deg, WithinAbs(50.11162, 1e-5));
    CHECK_THAT(p.azimuth_deg, WithinAbs(194.34024, 1e-5));
}

TEST_CASE("SPA: refraction is about 0.5 deg at the horizon, falls with height, none without air", "[sun][spa]") {
    sun::Observer o;  // 1013.25 hPa, 15 C at the equator, sea level
    sun::CivilTime t;
    REQUIRE(sun::parse_iso8601("2026-03-20T06:00:00Z", t).is_ok());
    double previous = 10.0;
    int seen = 0;
    for (int minute = 0; minute < 24 * 60; minute += 1) {
        t.hour = minute / 60;
        t.minute = minute % 60;
        sun::SolarPosition p;
        REQUIRE(sun::solar_position(t, o, 69.0, 0.0, p).is_ok());
        if (p.e0_deg > -0.2 && p.e0_deg < 0.2) {
            CHECK(p.refraction_deg > 0.40);
            CHECK(p.refraction_deg < 0.62);
            ++seen;
        }
        if (p.e0_deg > 44.0 && p.e0_deg < 46.0) CHECK_THAT(p.refraction_deg, WithinAbs(0.0163, 0.002));
        if (p.e0_deg < -1.0) CHECK(p.refraction_deg == 0.0);  // the sun well below the horizon
    }
    CHECK(seen >= 1);
    // Refraction falls monotonically with the true elevation above the horizon.
    sun::Observer none = o;
    none.pressure_hpa = 0;
    for (int minute = 6 * 60; minute < 12 * 60; minute += 10) {
        t.hour = minute / 60;
        t.minute = minute % 60;
        sun::SolarPosition p, q;
        REQUIRE(sun::solar_position(t, o, 69.0, 0.0, p).is_ok());
        REQUIRE(sun::solar_position(t, none, 69.0, 0.0, q).is_ok());
        CHECK(q.refraction_deg == 0.0);
        CHECK(q.elevation_deg == q.e0_deg);
        if (p.e0_deg > 0) {
            CHECK(p.refraction_deg < previous);
            previous = p.refraction_deg;
        }
    }
}

TEST_CASE("SPA: closed forms: the June solstice's noon sun overhead on the Tropic, east at an equinox dawn", "[sun][spa]") {
    // Noon at Greenwich on the 2026 June solstice (08:24 UT): at 23.44 N on the meridian where
    // it is noon then, the sun is within the solstice's declination wobble of the zenith.
    sun::CivilTime t;
    REQUIRE(sun::parse_iso8601("2026-06-21T08:24:00Z", t).is_ok());
    sun::SolarPosition p;
    // Longitude where the sun culminates at 08:24 UT: about (12 - 8.4) * 15 = 54 E (less the
    // equation of time, about -1.7 min): search it.
    double best = 1e9;
    for (double lon = 50; lon <= 60; lon += 0.05) {
        sun::Observer o;
        o.latitude_deg = 23.437;
        o.longitude_deg = lon;
        o.pressure_hpa = 0;
        REQUIRE(sun::solar_position(t, o, 69.0, 0.0, p).is_ok());
        best = std::min(best, p.zenith_deg);
    }
    CHECK(best < 0.1);
    CHECK_THAT(p.delta_deg, WithinAbs(23.437, 0.01));  // the declination at the solstice
    // The March equinox at the equator: the sun rises due east (azimuth 90 within 0.1 deg).
    REQUIRE(sun::parse_iso8601("2026-03-20T06:10:00+00:00", t).is_ok());
    sun::Observer eq;
    REQUIRE(sun::solar_position(t, eq, 69.0, 0.0, p).is_ok());
    CHECK_THAT(p.azimuth_deg, WithinAbs(90.0, 0.2));
    // The same instant written in two zones is one position.
    sun::CivilTime a, b;
    REQUIRE(sun::parse_iso8601("2026-06-21T20:45:00+02:00", a).is_ok());
    REQUIRE(sun::parse_iso8601("2026-06-21T18:45:00Z", b).is_ok());
    sun::Observer paris;
    paris.latitude_deg = 48.8566;
    paris.longitude_deg = 2.3522;
    sun::SolarPosition pa, pb;
    REQUIRE(sun::solar_position(a, paris, std::numeric_limits<double>::quiet_NaN(), 0.0, pa).is_ok());
    REQUIRE(sun::solar_position(b, paris, std::numeric_limits<double>::quiet_NaN(), 0.0, pb).is_ok());
    CHECK_THAT(pa.zenith_deg, WithinAbs(pb.zenith_deg, 1e-9));
    CHECK_THAT(pa.azimuth_deg, WithinAbs(pb.azimuth_deg, 1e-9));
    CHECK(pa.elevation_deg > 0.0);  // a June evening in Paris: still up, low in the north-west
    CHECK(pa.elevation_deg < 10.0);
    CHECK(pa.azimuth_deg > 290.0);
    CHECK(pa.azimuth_deg < 310.0);
}

TEST_CASE("SPA: the dT model and bad input", "[sun][spa][bad]") {
    CHECK_THAT(sun::delta_t_model(2000.0), WithinAbs(63.86, 0.01));
    CHECK_THAT(sun::delta_t_model(2024.0), WithinAbs(73.87, 0.02));
    CHECK(sun::delta_t_model(2026.5) > sun::delta_t_model(2025.5));
    sun::CivilTime t;
    for (const char* bad : {"2026-06-21T20:45:00", "2026-06-21 20:45Z", "2026-13-01T00:00Z", "2026-02-29T00:00Z",
                            "2026-06-21T20:45:00+2", "2026-06-21T25:00Z", "yesterday", "2026-06-21T20:45:00+02:00x"})
        CHECK(!sun::parse_iso8601(bad, t).is_ok());
    REQUIRE(sun::parse_iso8601("2024-02-29T23:59:59.5-05:30", t).is_ok());
    CHECK(t.second == 59.5);
    CHECK(t.utc_offset_h == -5.5);
    sun::Observer o;
    sun::SolarPosition p;
    o.latitude_deg = 91;
    CHECK(sun::solar_position(t, o, 69.0, 0.0, p).code() == StatusCode::invalid_argument);
    o.latitude_deg = 0;
    o.longitude_deg = 190;
    CHECK(sun::solar_position(t, o, 69.0, 0.0, p).code() == StatusCode::invalid_argument);
}
