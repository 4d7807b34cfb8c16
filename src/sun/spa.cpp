// NREL's Solar Position Algorithm (include/sunshift/sun/spa.h lists the steps; the equation
// numbers below are the report's). All angles in degrees unless a name ends in _rad; double
// precision throughout (JD ~ 2.45e6 days needs it: one ulp is 40 microseconds).
#include <sunshift/sun/spa.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <numbers>

#include "sun/spa_terms.h"

namespace sunshift::sun {
namespace {

using namespace spa_terms;

constexpr double kPi = std::numbers::pi;
double rad(double d) { return d * kPi / 180.0; }
double deg(double r) { return r * 180.0 / kPi; }
double limit_360(double d) {
    d = std::fmod(d, 360.0);
    return d < 0 ? d + 360.0 : d;
}

// eq. 9-10: one series sum_k A cos(B + C JME).
template <std::size_t N>
double series(const Term (&terms)[N], double jme) {
    double s = 0.0;
    for (const Term& t : terms) s += t.a * std::cos(t.b + t.c * jme);
    return s;
}

// eq. 11: (X0 + X1 JME + X2 JME^2 + ...) / 1e8, Horner.
double polynomial(const double* x, int n, double jme) {
    double s = 0.0;
    for (int i = n - 1; i >= 0; --i) s = s * jme + x[i];
    return s / 1e8;
}

double third_order(double a, double b, double c, double d, double x) { return ((d * x + c) * x + b) * x + a; }

}  // namespace

// --- Time ---------------------------------------------------------------------------------

Status parse_iso8601(const std::string& text, CivilTime& out) {
    const auto bad = [&] {
        return Status::invalid_argument("time '" + text +
                                        "': want ISO 8601 with a zone, e.g. 2026-06-21T20:45:00+02:00 or "
                                        "2026-06-21T18:45:00Z");
    };
    CivilTime t;
    int n = 0;
    if (std::sscanf(text.c_str(), "%d-%d-%dT%d:%d%n", &t.year, &t.month, &t.day, &t.hour, &t.minute, &n) != 5)
        return bad();
    std::size_t i = std::size_t(n);
    if (i < text.size() && text[i] == ':') {
        char* end = nullptr;
        t.second = std::strtod(text.c_str() + i + 1, &end);
        if (end == text.c_str() + i + 1) return bad();
        i = std::size_t(end - text.c_str());
    }
    if (i >= text.size()) return bad();  // no zone
    if (text[i] == 'Z' || text[i] == 'z') {
        if (i + 1 != text.size()) return bad();
        t.utc_offset_h = 0.0;
    } else if (text[i] == '+' || text[i] == '-') {
        const double sign = text[i] == '-' ? -1.0 : 1.0;
        const std::string z = text.substr(i + 1);
        int hh = 0, mm = 0;
        if (z.size() == 5 && z[2] == ':' && std::isdigit(z[0]) && std::isdigit(z[1]) && std::isdigit(z[3]) && std::isdigit(z[4])) {
            hh = std::atoi(z.substr(0, 2).c_str());
            mm = std::atoi(z.substr(3, 2).c_str());
        } else if (z.size() == 4 && std::isdigit(z[0]) && std::isdigit(z[1]) && std::isdigit(z[2]) && std::isdigit(z[3])) {
            hh = std::atoi(z.substr(0, 2).c_str());
            mm = std::atoi(z.substr(2, 2).c_str());
        } else if (z.size() == 2 && std::isdigit(z[0]) && std::isdigit(z[1])) {
            hh = std::atoi(z.c_str());
        } else {
            return bad();
        }
        if (hh > 14 || mm > 59) return bad();
        t.utc_offset_h = sign * (hh + mm / 60.0);
    } else {
        return bad();
    }
    static const int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (t.year % 4 == 0 && t.year % 100 != 0) || t.year % 400 == 0;
    if (t.month < 1 || t.month > 12 || t.day < 1 || t.day > kDays[t.month - 1] ||
        (t.month == 2 && t.day == 29 && !leap) || t.hour < 0 || t.hour > 24 || t.minute < 0 || t.minute > 59 ||
        !(t.second >= 0.0 && t.second < 61.0))
        return bad();
    out = t;
    return Status::ok();
}

double delta_t_model(double y) {
    // Espenak & Meeus 2006, by range (seconds).
    if (y >= 1900 && y < 1920) {
        const double t = y - 1900;
        return (((-0.000197 * t + 0.0061966) * t - 0.0598939) * t + 1.494119) * t - 2.79;
    }
    if (y >= 1920 && y < 1941) {
        const double t = y - 1920;
        return ((0.0020936 * t - 0.076100) * t + 0.84493) * t + 21.20;
    }
    if (y >= 1941 && y < 1961) {
        const double t = y - 1950;
        return 29.07 + 0.407 * t - t * t / 233.0 + t * t * t / 2547.0;
    }
    if (y >= 1961 && y < 1986) {
        const double t = y - 1975;
        return 45.45 + 1.067 * t - t * t / 260.0 - t * t * t / 718.0;
    }
    if (y >= 1986 && y < 2005) {
        const double t = y - 2000;
        return ((((0.00002373599 * t + 0.000651814) * t + 0.0017275) * t - 0.060374) * t + 0.3345) * t + 63.86;
    }
    if (y >= 2005 && y < 2050) {
        const double t = y - 2000;
        return 62.92 + 0.32217 * t + 0.005589 * t * t;
    }
    const double u = (y - 1820) / 100.0;
    if (y >= 2050 && y < 2150) return -20 + 32 * u * u - 0.5628 * (2150 - y);
    return -20 + 32 * u * u;  // the long-term parabola elsewhere
}

// --- The algorithm ------------------------------------------------------------------------

Status solar_position(const CivilTime& time, const Observer& obs, double delta_t_s, double delta_ut1_s,
                      SolarPosition& out) {
    if (!(obs.latitude_deg >= -90 && obs.latitude_deg <= 90))
        return Status::invalid_argument("latitude must be in [-90, 90] degrees");
    if (!(obs.longitude_deg >= -180 && obs.longitude_deg <= 180))
        return Status::invalid_argument("longitude must be in [-180, 180] degrees (east positive)");
    if (!(obs.elevation_m >= -6500000 && obs.elevation_m <= 1e5))
        return Status::invalid_argument("elevation must be in [-6500000, 100000] m");
    if (!(obs.pressure_hpa >= 0 && obs.pressure_hpa <= 5000))
        return Status::invalid_argument("pressure must be in [0, 5000] hPa");
    if (!(obs.temperature_c > -273 && obs.temperature_c <= 6000))
        return Status::invalid_argument("temperature must be in (-273, 6000] C");
    if (time.year < -2000 || time.year > 6000) return Status::invalid_argument("year must be in [-2000, 6000]");
    if (!(std::fabs(delta_ut1_s) < 1.0)) return Status::invalid_argument("delta UT1 must be within +-1 s");
    SolarPosition p;
    const double decimal_year = time.year + (time.month - 0.5) / 12.0;
    p.delta_t_s = std::isnan(delta_t_s) ? delta_t_model(decimal_year) : delta_t_s;
    if (!(std::fabs(p.delta_t_s) <= 8000)) return Status::invalid_argument("delta T must be within +-8000 s");

    // 3.1 Julian day (eq. 4): the day's fraction in UT (the civil time less its offset).
    int y = time.year, m = time.month;
    const double d = time.day +
                     (time.hour - time.utc_offset_h + (time.minute + (time.second + delta_ut1_s) / 60.0) / 60.0) / 24.0;
    if (m < 3) {
        y -= 1;
        m += 12;
    }
    double jd = std::floor(365.25 * (y + 4716.0)) + std::floor(30.6001 * (m + 1)) + d - 1524.5;
    if (jd > 2299160.0) {  // Gregorian calendar from 1582-10-15
        const double a = std::floor(y / 100.0);
        jd += 2.0 - a + std::floor(a / 4.0);
    }
    p.jd = jd;
    p.jde = jd + p.delta_t_s / 86400.0;              // eq. 5
    p.jc = (jd - 2451545.0) / 36525.0;               // eq. 6
    p.jce = (p.jde - 2451545.0) / 36525.0;           // eq. 7
    p.jme = p.jce / 10.0;                            // eq. 8
    const double jme = p.jme, jce = p.jce;

    // 3.2 heliocentric longitude, latitude and radius (eq. 9-14).
    const double l[6] = {series(kL0, jme), series(kL1, jme), series(kL2, jme),
                         series(kL3, jme), series(kL4, jme), series(kL5, jme)};
    const double b[2] = {series(kB0, jme), series(kB1, jme)};
    const double r[5] = {series(kR0, jme), series(kR1, jme), series(kR2, jme), series(kR3, jme), series(kR4, jme)};
    p.l_deg = limit_360(deg(polynomial(l, 6, jme)));
    p.b_deg = deg(polynomial(b, 2, jme));
    p.r_au = polynomial(r, 5, jme);

    // 3.3 geocentric longitude and latitude (eq. 13-14).
    p.theta_deg = limit_360(p.l_deg + 180.0);
    p.beta_deg = -p.b_deg;

    // 3.4 nutation (eq. 15-23): the five arguments, then the 63 terms.
    const double x[5] = {
        third_order(297.85036, 445267.111480, -0.0019142, 1.0 / 189474.0, jce),   // mean elongation Moon-Sun
        third_order(357.52772, 35999.050340, -0.0001603, -1.0 / 300000.0, jce),   // mean anomaly, Sun
        third_order(134.96298, 477198.867398, 0.0086972, 1.0 / 56250.0, jce),     // mean anomaly, Moon
        third_order(93.27191, 483202.017538, -0.0036825, 1.0 / 327270.0, jce),    // Moon's argument of latitude
        third_order(125.04452, -1934.136261, 0.0020708, 1.0 / 450000.0, jce)};    // Moon's ascending node
    double dpsi = 0.0, deps = 0.0;
    for (const NutationTerm& t : kNutation) {
        double arg = 0.0;
        for (int j = 0; j < 5; ++j) arg += x[j] * t.y[j];
        dpsi += (t.a + t.b * jce) * std::sin(rad(arg));
        deps += (t.c + t.d * jce) * std::cos(rad(arg));
    }
    p.dpsi_deg = dpsi / 36000000.0;
    p.deps_deg = deps / 36000000.0;

    // 3.5 true obliquity of the ecliptic (eq. 24-25), U = JME / 10, arcseconds.
    static const double kEps[] = {84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45};
    const double u = jme / 10.0;
    double eps0 = 0.0;
    for (int i = int(std::size(kEps)) - 1; i >= 0; --i) eps0 = eps0 * u + kEps[i];
    p.eps_deg = eps0 / 3600.0 + p.deps_deg;

    // 3.6-3.7 aberration (eq. 26) and the apparent longitude (eq. 27).
    p.dtau_deg = -20.4898 / (3600.0 * p.r_au);
    p.lambda_deg = p.theta_deg + p.dpsi_deg + p.dtau_deg;

    // 3.8 apparent sidereal time at Greenwich (eq. 28-29).
    const double nu0 = limit_360(280.46061837 + 360.98564736629 * (jd - 2451545.0) + 0.000387933 * p.jc * p.jc -
                                 p.jc * p.jc * p.jc / 38710000.0);
    p.nu_deg = nu0 + p.dpsi_deg * std::cos(rad(p.eps_deg));

    // 3.9-3.10 geocentric right ascension and declination (eq. 30-31).
    const double lam = rad(p.lambda_deg), eps = rad(p.eps_deg), beta = rad(p.beta_deg);
    p.alpha_deg = limit_360(deg(std::atan2(std::sin(lam) * std::cos(eps) - std::tan(beta) * std::sin(eps), std::cos(lam))));
    p.delta_deg = deg(std::asin(std::sin(beta) * std::cos(eps) + std::cos(beta) * std::sin(eps) * std::sin(lam)));

    // 3.11 local hour angle (eq. 32).
    p.h_deg = limit_360(p.nu_deg + obs.longitude_deg - p.alpha_deg);

    // 3.12 topocentric right ascension and declination (eq. 33-38): the parallax of the
    // observer, u the reduced latitude on the ellipsoid (b/a = 0.99664719), E/6378140 m.
    const double xi = rad(8.794 / (3600.0 * p.r_au));
    const double phi = rad(obs.latitude_deg);
    const double uu = std::atan(0.99664719 * std::tan(phi));
    const double xx = std::cos(uu) + obs.elevation_m / 6378140.0 * std::cos(phi);
    const double yy = 0.99664719 * std::sin(uu) + obs.elevation_m / 6378140.0 * std::sin(phi);
    const double h = rad(p.h_deg), delta = rad(p.delta_deg);
    const double dalpha =
        std::atan2(-xx * std::sin(xi) * std::sin(h), std::cos(delta) - xx * std::sin(xi) * std::cos(h));
    p.alpha_prime_deg = p.alpha_deg + deg(dalpha);
    const double delta_p = std::atan2((std::sin(delta) - yy * std::sin(xi)) * std::cos(dalpha),
                                      std::cos(delta) - xx * std::sin(xi) * std::cos(h));
    p.delta_prime_deg = deg(delta_p);

    // 3.13 topocentric hour angle (eq. 39).
    p.h_prime_deg = p.h_deg - deg(dalpha);
    const double hp = rad(p.h_prime_deg);

    // 3.14 topocentric elevation, refraction, zenith (eq. 40-44).
    p.e0_deg = deg(std::asin(std::sin(phi) * std::sin(delta_p) + std::cos(phi) * std::cos(delta_p) * std::cos(hp)));
    constexpr double kSunRadius = 0.26667, kHorizonRefraction = 0.5667;
    p.refraction_deg = 0.0;
    if (obs.pressure_hpa > 0 && p.e0_deg >= -(kSunRadius + kHorizonRefraction))
        p.refraction_deg = (obs.pressure_hpa / 1010.0) * (283.0 / (273.0 + obs.temperature_c)) * 1.02 /
                           (60.0 * std::tan(rad(p.e0_deg + 10.3 / (p.e0_deg + 5.11))));
    p.elevation_deg = p.e0_deg + p.refraction_deg;
    p.zenith_deg = 90.0 - p.elevation_deg;

    // 3.15 topocentric azimuth (eq. 45-46): astronomers' (from south, westward), then + 180.
    const double gamma = limit_360(deg(std::atan2(std::sin(hp), std::cos(hp) * std::sin(phi) - std::tan(delta_p) * std::cos(phi))));
    p.azimuth_deg = limit_360(gamma + 180.0);
    out = p;
    return Status::ok();
}

}  // namespace sunshift::sun
