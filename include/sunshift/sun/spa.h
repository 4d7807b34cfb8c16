// The sun's position in the sky for a place and a time: NREL's Solar Position Algorithm (Reda
// & Andreas 2004, "Solar Position Algorithm for Solar Radiation Applications", NREL/TP-560-
// 34302, revised 2008), stated uncertainty +-0.0003 degrees from the year -2000 to 6000.
//
// The steps, as the report numbers them (src/sun/spa.cpp computes them in this order):
//   3.1  Julian day JD of the UT instant, the ephemeris day JDE = JD + dT / 86400 (dT = TT - UT),
//        their centuries JC, JCE from J2000.0 and the ephemeris millennium JME = JCE / 10.
//   3.2  the Earth's heliocentric longitude L, latitude B (ecliptic, of date) and radius R
//        (AU) from the VSOP87 periodic terms: X_i = sum_k A_k cos(B_k + C_k JME), X = sum_i
//        X_i JME^i / 1e8 (radians for L and B).
//   3.3  the geocentric longitude Theta = L + 180 deg and latitude beta = -B.
//   3.4  the nutation in longitude dpsi and in obliquity deps: 63 terms in the five
//        arguments of the Moon and the Sun (mean elongation, anomalies, argument of latitude,
//        ascending node), polynomials in JCE.
//   3.5  the obliquity of the ecliptic eps = eps0(U = JME / 10) / 3600 + deps (Laskar's
//        10th-degree polynomial in arcseconds).
//   3.6  the aberration correction dtau = -20.4898" / R.
//   3.7  the apparent sun longitude lambda = Theta + dpsi + dtau.
//   3.8  the apparent sidereal time at Greenwich nu = nu0 + dpsi cos eps.
//   3.9-3.10  the geocentric right ascension alpha and declination delta.
//   3.11 the observer's local hour angle H = nu + longitude - alpha.
//   3.12-3.13 the topocentric alpha', delta', H': the parallax of an observer at latitude phi
//        and elevation E on the oblate Earth (equatorial horizontal parallax 8.794" / R).
//   3.14 the topocentric elevation e0, the refraction de (Bennett's formula scaled by pressure
//        and temperature; applied while the sun is not below -(0.26667 + 0.5667) deg, its
//        radius and the horizon's refraction), e = e0 + de, the zenith angle 90 - e.
//   3.15 the topocentric azimuth, eastward from north.
#pragma once

#include <string>

#include <sunshift/core/status.h>

namespace sunshift::sun {

/// An instant as civil time with its offset from UTC.
struct CivilTime {
    int year = 2000, month = 1, day = 1;  ///< Gregorian calendar (Julian before 1582-10-15)
    int hour = 12, minute = 0;
    double second = 0.0;
    double utc_offset_h = 0.0;  ///< hours east of UTC (+02:00 -> 2)
};

/// Parse ISO 8601 "YYYY-MM-DDTHH:MM[:SS[.fff]](Z|+HH:MM|-HH:MM|+HHMM|+HH)"; a zone is required
/// (a time without one is ambiguous on a render farm whose nodes run in other zones).
Status parse_iso8601(const std::string& text, CivilTime& out);

/// The observer and the air (SPA's inputs besides the time).
struct Observer {
    double latitude_deg = 0.0;    ///< geodetic, north positive, [-90, 90]
    double longitude_deg = 0.0;   ///< east positive, [-180, 180]
    double elevation_m = 0.0;     ///< above sea level
    double pressure_hpa = 1013.25;  ///< annual mean local pressure; 0: no refraction
    double temperature_c = 15.0;    ///< annual mean local temperature
};

/// Every intermediate value of the report's steps (degrees unless stated), for checking
/// against its published example.
struct SolarPosition {
    double jd = 0, jde = 0, jc = 0, jce = 0, jme = 0;
    double l_deg = 0, b_deg = 0, r_au = 0;  ///< heliocentric
    double theta_deg = 0, beta_deg = 0;     ///< geocentric longitude, latitude
    double dpsi_deg = 0, deps_deg = 0, eps_deg = 0;
    double dtau_deg = 0, lambda_deg = 0, nu_deg = 0;
    double alpha_deg = 0, delta_deg = 0;  ///< geocentric right ascension, declination
    double h_deg = 0;                     ///< local hour angle
    double alpha_prime_deg = 0, delta_prime_deg = 0, h_prime_deg = 0;  ///< topocentric
    double e0_deg = 0;          ///< topocentric elevation without refraction
    double refraction_deg = 0;  ///< de
    double elevation_deg = 0;   ///< e = e0 + de
    double zenith_deg = 0;      ///< 90 - e
    double azimuth_deg = 0;     ///< topocentric, from north, eastward, [0, 360)
    double delta_t_s = 0;       ///< TT - UT used
};

/// dT = TT - UT (seconds) at a decimal year, from Espenak & Meeus's polynomials (NASA, "Five
/// Millennium Canon of Solar Eclipses", 2006): measured values fitted to 2005, extrapolated
/// after, about 5 s too large in the 2020s (the true dT was 69.2 s in 2024, the model says
/// 73.9; 5 s move the sun by about 0.02 deg). Pass the measured value for better.
double delta_t_model(double decimal_year);

/// The sun's position at `time` for `observer`. `delta_t_s`: TT - UT in seconds (NaN: from
/// delta_t_model); `delta_ut1_s`: UT1 - UTC (|x| < 1 s, 0 when unknown). invalid_argument for
/// a time or a place out of range.
Status solar_position(const CivilTime& time, const Observer& observer, double delta_t_s, double delta_ut1_s,
                      SolarPosition& out);

}  // namespace sunshift::sun
