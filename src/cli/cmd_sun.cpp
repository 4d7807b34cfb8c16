// `sunshift sun --lat DEG --lon DEG --at TIME`: where the sun is (NREL SPA, sun/spa.h) for a
// place and an instant, as text or one JSON object.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include <sunshift/sun/spa.h>

#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct SunOptions {
    double lat = 0, lon = 0;
    std::string at;
    double elevation_m = 0.0, pressure_hpa = 1013.25, temperature_c = 15.0;
    double delta_t = std::numeric_limits<double>::quiet_NaN(), delta_ut1 = 0.0;
    bool json = false;
};

int run_sun(const SunOptions& o) {
    sun::CivilTime t;
    if (int rc = report(sun::parse_iso8601(o.at, t))) return rc;
    sun::Observer obs;
    obs.latitude_deg = o.lat;
    obs.longitude_deg = o.lon;
    obs.elevation_m = o.elevation_m;
    obs.pressure_hpa = o.pressure_hpa;
    obs.temperature_c = o.temperature_c;
    sun::SolarPosition p;
    if (int rc = report(sun::solar_position(t, obs, o.delta_t, o.delta_ut1, p))) return rc;
    const bool dt_given = !std::isnan(o.delta_t);
    if (o.json) {
        nlohmann::ordered_json j;
        j["zenith_deg"] = p.zenith_deg;
        j["elevation_deg"] = p.elevation_deg;
        j["azimuth_deg"] = p.azimuth_deg;
        j["refracted"] = o.pressure_hpa > 0;
        j["elevation_unrefracted_deg"] = p.e0_deg;
        j["refraction_deg"] = p.refraction_deg;
        j["declination_deg"] = p.delta_prime_deg;
        j["right_ascension_deg"] = p.alpha_prime_deg;
        j["hour_angle_deg"] = p.h_prime_deg;
        j["geocentric"] = {{"declination_deg", p.delta_deg}, {"right_ascension_deg", p.alpha_deg},
                           {"earth_sun_distance_au", p.r_au}};
        j["julian_day"] = p.jd;
        j["delta_t_s"] = p.delta_t_s;
        j["inputs"] = {{"time", o.at},
                       {"utc_offset_h", t.utc_offset_h},
                       {"latitude_deg", o.lat},
                       {"longitude_deg", o.lon},
                       {"elevation_m", o.elevation_m},
                       {"pressure_hpa", o.pressure_hpa},
                       {"temperature_c", o.temperature_c},
                       {"delta_t_s", p.delta_t_s},
                       {"delta_t_source", dt_given ? "flag" : "Espenak & Meeus 2006 model"},
                       {"delta_ut1_s", o.delta_ut1}};
        j["algorithm"] = "NREL SPA (Reda & Andreas 2004)";
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    std::printf("sun at %s, %.6f N %.6f E, %.0f m:\n", o.at.c_str(), o.lat, o.lon, o.elevation_m);
    std::printf("  elevation %.5f deg (%s), azimuth %.5f deg from north, zenith %.5f deg\n", p.elevation_deg,
                o.pressure_hpa > 0 ? "refracted" : "no refraction", p.azimuth_deg, p.zenith_deg);
    std::printf("  declination %.5f deg, hour angle %.5f deg, dT %.1f s (%s)\n", p.delta_prime_deg, p.h_prime_deg,
                p.delta_t_s, dt_given ? "--delta-t" : "model");
    return kExitOk;
}

}  // namespace

RunFn add_sun_command(CLI::App& app) {
    auto o = std::make_shared<SunOptions>();
    CLI::App* cmd = app.add_subcommand("sun", "The sun's position for a place and a time (NREL SPA, +-0.0003 deg)");
    cmd->add_option("--lat", o->lat, "Latitude, degrees north")->required()->check(CLI::Range(-90.0, 90.0));
    cmd->add_option("--lon", o->lon, "Longitude, degrees east")->required()->check(CLI::Range(-180.0, 180.0));
    cmd->add_option("--at", o->at, "ISO 8601 time with its zone: 2026-06-21T20:45:00+02:00 or ...Z")->required();
    cmd->add_option("--elevation-m", o->elevation_m, "Observer's height above sea level, m")->capture_default_str();
    cmd->add_option("--pressure", o->pressure_hpa, "Air pressure for the refraction, hPa (0: none)")
        ->capture_default_str();
    cmd->add_option("--temperature", o->temperature_c, "Air temperature for the refraction, C")->capture_default_str();
    cmd->add_option("--delta-t", o->delta_t,
                    "TT - UT in seconds (default: Espenak & Meeus's model; 69.2 s measured in 2024)");
    cmd->add_option("--delta-ut1", o->delta_ut1, "UT1 - UTC in seconds (|x| < 1; default 0)")->capture_default_str();
    cmd->add_flag("--json", o->json, "One JSON object: zenith_deg, elevation_deg, azimuth_deg, ... and the inputs");
    return [o] { return run_sun(*o); };
}

}  // namespace sunshift::cli
