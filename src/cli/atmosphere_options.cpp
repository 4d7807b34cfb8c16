// Atmosphere options, default cache folder, progress bar.
#include "atmosphere_options.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace sunshift::cli {

void add_atmosphere_options(CLI::App& cmd, AtmosphereOptions& o) {
    cmd.add_option("--atmosphere", o.settings_file,
                   "Atmosphere settings JSON (keys as printed by 'sunshift precompute --dump-settings')");
    cmd.add_option("--haze", o.haze, "Aerosol density scale (1 = clear, 3-5 = hazy)")
        ->check(CLI::Range(0.0, 50.0));
    cmd.add_option("--ground-albedo", o.ground_albedo, "Ground albedo [0, 1]")
        ->check(CLI::Range(0.0, 1.0));
    cmd.add_option("--orders", o.orders, "Scattering orders to precompute (default 4)")
        ->check(CLI::Range(1, 10));
    cmd.add_option("--cache-dir", o.cache_dir,
                   "LUT cache folder (default: $SUNSHIFT_CACHE_DIR, else $XDG_CACHE_HOME/sunshift, "
                   "else ~/.cache/sunshift)");
    cmd.add_flag("--no-cache", o.no_cache, "Neither read nor write the LUT cache");
}

Status resolve_atmosphere(const AtmosphereOptions& o, atmosphere::AtmosphereSettings& s,
                          atmosphere::CacheSettings& cache) {
    s = atmosphere::AtmosphereSettings{};
    if (!o.settings_file.empty()) {
        std::ifstream f(o.settings_file);
        if (!f) return Status::bad_input(o.settings_file + ": cannot open atmosphere settings");
        std::stringstream ss;
        ss << f.rdbuf();
        const Status st = atmosphere::from_json(ss.str(), s);
        if (!st.is_ok()) return Status(st.code(), o.settings_file + ": " + st.message());
    }
    if (o.haze >= 0.0) s.mie_density_scale = o.haze;
    if (o.ground_albedo >= 0.0) s.ground_albedo = o.ground_albedo;
    if (o.orders > 0) s.scattering_orders = o.orders;
    SUNSHIFT_RETURN_IF_ERROR(atmosphere::validate(s));

    cache = atmosphere::CacheSettings{};
    if (o.no_cache) return Status::ok();
    if (!o.cache_dir.empty()) {
        cache.dir = o.cache_dir;
    } else if (const char* env = std::getenv("SUNSHIFT_CACHE_DIR"); env && *env) {
        cache.dir = env;
    } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        cache.dir = std::string(xdg) + "/sunshift";
    } else if (const char* home = std::getenv("HOME"); home && *home) {
        cache.dir = std::string(home) + "/.cache/sunshift";
    }
    return Status::ok();
}

atmosphere::ProgressFn progress_display(bool quiet) {
    if (quiet) return {};
    const bool tty = ::isatty(STDERR_FILENO);
    return [tty](double f, const char* step) {
        const int width = 30, filled = int(f * width + 0.5);
        if (tty) {
            std::fprintf(stderr, "\rprecomputing atmosphere [%-*s] %3.0f%% %-20s", width,
                         std::string(std::size_t(filled), '#').c_str(), 100.0 * f, step);
            if (f >= 1.0) std::fprintf(stderr, "\n");
        } else {
            std::fprintf(stderr, "precomputing atmosphere: %3.0f%% %s\n", 100.0 * f, step);
        }
        std::fflush(stderr);
    };
}

Status load_atmosphere(const AtmosphereOptions& o, bool quiet, const ExecContext& ctx,
                       atmosphere::AtmosphereLuts& luts, atmosphere::CacheOutcome* outcome) {
    atmosphere::AtmosphereSettings settings;
    atmosphere::CacheSettings cache;
    SUNSHIFT_RETURN_IF_ERROR(resolve_atmosphere(o, settings, cache));
    return atmosphere::get_luts(luts, settings, cache, ctx, progress_display(quiet), outcome);
}

}  // namespace sunshift::cli
