// CLI options shared by the commands that use the atmosphere: the settings file, haze and
// albedo overrides, the LUT cache folder and the progress display.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/atmosphere/cache.h>
#include <sunshift/atmosphere/settings.h>
#include <sunshift/core/exec.h>

namespace sunshift::cli {

struct AtmosphereOptions {
    std::string settings_file;  ///< JSON, see `sunshift precompute --dump-settings`
    double haze = -1.0;         ///< mie_density_scale override (< 0: keep)
    double ground_albedo = -1.0;
    int orders = 0;             ///< scattering orders override (0: keep)
    std::string cache_dir;      ///< empty: SUNSHIFT_CACHE_DIR, XDG_CACHE_HOME/sunshift, ~/.cache/sunshift
    bool no_cache = false;
};

void add_atmosphere_options(CLI::App& cmd, AtmosphereOptions& o);

/// Build the settings and the cache settings (reads the environment for the default cache
/// folder: this is the CLI layer).
Status resolve_atmosphere(const AtmosphereOptions& o, atmosphere::AtmosphereSettings& settings,
                          atmosphere::CacheSettings& cache);

/// A progress display for the precompute on stderr (a bar on a terminal, one line per step
/// otherwise); empty when quiet.
atmosphere::ProgressFn progress_display(bool quiet);

/// LUTs through the cache, with a progress bar on stderr unless quiet.
Status load_atmosphere(const AtmosphereOptions& o, bool quiet, const ExecContext& ctx,
                       atmosphere::AtmosphereLuts& luts, atmosphere::CacheOutcome* outcome = nullptr);

}  // namespace sunshift::cli
