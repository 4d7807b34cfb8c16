// AtmosphereSettings validation, JSON and cache key.
#include <sunshift/atmosphere/settings.h>

#include <cmath>
#include <cstdint>

#include <nlohmann/json.hpp>

namespace sunshift::atmosphere {
namespace {

// Bump when the LUT layout or the precompute changes: old cache files then miss.
constexpr int kLutFormatVersion = 5;

// One table of (name, pointer) drives JSON in both directions.
template <class Fn>
void for_each_field(AtmosphereSettings& s, Fn&& fn) {
    fn("bottom_radius_m", s.bottom_radius_m);
    fn("top_radius_m", s.top_radius_m);
    fn("rayleigh_k", s.rayleigh_k);
    fn("rayleigh_scale_height_m", s.rayleigh_scale_height_m);
    fn("mie_angstrom_alpha", s.mie_angstrom_alpha);
    fn("mie_angstrom_beta", s.mie_angstrom_beta);
    fn("mie_scale_height_m", s.mie_scale_height_m);
    fn("mie_single_scattering_albedo", s.mie_single_scattering_albedo);
    fn("mie_phase_g", s.mie_phase_g);
    fn("mie_density_scale", s.mie_density_scale);
    fn("ozone", s.ozone);
    fn("ozone_dobson", s.ozone_dobson);
    fn("ground_albedo", s.ground_albedo);
    fn("solar_spectrum", s.solar_spectrum);
    fn("sun_angular_radius_rad", s.sun_angular_radius_rad);
    fn("max_sun_zenith_deg", s.max_sun_zenith_deg);
    fn("scattering_orders", s.scattering_orders);
    fn("transmittance_width", s.transmittance_width);
    fn("transmittance_height", s.transmittance_height);
    fn("scattering_r", s.scattering_r);
    fn("scattering_mu", s.scattering_mu);
    fn("scattering_mu_s", s.scattering_mu_s);
    fn("scattering_nu", s.scattering_nu);
    fn("irradiance_width", s.irradiance_width);
    fn("irradiance_height", s.irradiance_height);
}

Status range(const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
        return Status::invalid_argument(std::string("atmosphere: ") + name + " must be in [" +
                                        std::to_string(lo) + ", " + std::to_string(hi) +
                                        "], got " + std::to_string(v));
    return Status::ok();
}

}  // namespace

Status validate(const AtmosphereSettings& s) {
    SUNSHIFT_RETURN_IF_ERROR(range("bottom_radius_m", s.bottom_radius_m, 1e3, 1e8));
    SUNSHIFT_RETURN_IF_ERROR(range("top_radius_m", s.top_radius_m, s.bottom_radius_m + 1e3, 2e8));
    SUNSHIFT_RETURN_IF_ERROR(range("rayleigh_k", s.rayleigh_k, 0.0, 1e-3));
    SUNSHIFT_RETURN_IF_ERROR(range("rayleigh_scale_height_m", s.rayleigh_scale_height_m, 100, 1e9));
    SUNSHIFT_RETURN_IF_ERROR(range("mie_angstrom_alpha", s.mie_angstrom_alpha, -4, 4));
    SUNSHIFT_RETURN_IF_ERROR(range("mie_angstrom_beta", s.mie_angstrom_beta, 0, 1));
    SUNSHIFT_RETURN_IF_ERROR(range("mie_scale_height_m", s.mie_scale_height_m, 10, 1e9));
    SUNSHIFT_RETURN_IF_ERROR(range("mie_single_scattering_albedo", s.mie_single_scattering_albedo, 0, 1));
    SUNSHIFT_RETURN_IF_ERROR(range("mie_phase_g", s.mie_phase_g, -0.99, 0.99));
    SUNSHIFT_RETURN_IF_ERROR(range("mie_density_scale", s.mie_density_scale, 0, 50));
    SUNSHIFT_RETURN_IF_ERROR(range("ozone_dobson", s.ozone_dobson, 0, 1000));
    SUNSHIFT_RETURN_IF_ERROR(range("ground_albedo", s.ground_albedo, 0, 1));
    SUNSHIFT_RETURN_IF_ERROR(range("sun_angular_radius_rad", s.sun_angular_radius_rad, 1e-4, 0.2));
    SUNSHIFT_RETURN_IF_ERROR(range("max_sun_zenith_deg", s.max_sun_zenith_deg, 90, 120));
    SUNSHIFT_RETURN_IF_ERROR(range("scattering_orders", s.scattering_orders, 1, 10));
    SUNSHIFT_RETURN_IF_ERROR(range("transmittance_width", s.transmittance_width, 4, 4096));
    SUNSHIFT_RETURN_IF_ERROR(range("transmittance_height", s.transmittance_height, 4, 4096));
    SUNSHIFT_RETURN_IF_ERROR(range("scattering_r", s.scattering_r, 4, 256));
    SUNSHIFT_RETURN_IF_ERROR(range("scattering_mu", s.scattering_mu, 8, 1024));
    SUNSHIFT_RETURN_IF_ERROR(range("scattering_mu_s", s.scattering_mu_s, 4, 256));
    SUNSHIFT_RETURN_IF_ERROR(range("scattering_nu", s.scattering_nu, 2, 64));
    SUNSHIFT_RETURN_IF_ERROR(range("irradiance_width", s.irradiance_width, 4, 1024));
    SUNSHIFT_RETURN_IF_ERROR(range("irradiance_height", s.irradiance_height, 4, 1024));
    if (s.scattering_mu % 2 != 0)
        return Status::invalid_argument("atmosphere: scattering_mu must be even");
    return Status::ok();
}

std::string to_json(const AtmosphereSettings& s) {
    nlohmann::ordered_json j;
    AtmosphereSettings copy = s;
    for_each_field(copy, [&](const char* name, auto& v) { j[name] = v; });
    return j.dump(2);
}

Status from_json(const std::string& text, AtmosphereSettings& out) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
        return Status::bad_input(std::string("atmosphere JSON: ") + e.what());
    }
    if (!j.is_object()) return Status::bad_input("atmosphere JSON: expected an object");
    AtmosphereSettings s;
    std::size_t known = 0;
    Status status;
    for_each_field(s, [&](const char* name, auto& v) {
        if (!j.contains(name) || !status.is_ok()) return;
        ++known;
        try {
            v = j.at(name).get<std::remove_reference_t<decltype(v)>>();
        } catch (const std::exception& e) {
            status = Status::bad_input(std::string("atmosphere JSON: ") + name + ": " + e.what());
        }
    });
    SUNSHIFT_RETURN_IF_ERROR(status);
    if (known != j.size()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
            bool found = false;
            for_each_field(s, [&](const char* name, auto&) { found = found || it.key() == name; });
            if (!found) return Status::bad_input("atmosphere JSON: unknown key '" + it.key() + "'");
        }
    }
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    out = s;
    return Status::ok();
}

std::uint64_t settings_hash(const AtmosphereSettings& s) {
    // FNV-1a over the canonical JSON (every field, full precision) and the format version.
    const std::string text = to_json(s) + "#lut-format-" + std::to_string(kLutFormatVersion);
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (unsigned char c : text) {
        h ^= c;
        h *= 0x100000001b3ULL;
    }
    return h;
}

}  // namespace sunshift::atmosphere
