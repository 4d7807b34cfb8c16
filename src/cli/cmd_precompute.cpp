// `sunshift precompute`: fill the atmosphere LUT cache and the cloud-noise cache beside it
// (e.g. once per render-farm job array, before the frames start), with a progress bar, and
// print where the files are.
#include <cstdio>
#include <memory>

#include <sunshift/clouds/noise.h>
#include <sunshift/core/timer.h>

#include "args.h"
#include "atmosphere_options.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct PrecomputeOptions {
    CommonOptions common;
    AtmosphereOptions atmosphere;
    bool force = false;
    bool dump_settings = false;
};

int run_precompute(PrecomputeOptions& o) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    atmosphere::AtmosphereSettings settings;
    atmosphere::CacheSettings cache;
    if (int rc = report(resolve_atmosphere(o.atmosphere, settings, cache))) return rc;
    if (o.dump_settings) {
        std::printf("%s\n", atmosphere::to_json(settings).c_str());
        return kExitOk;
    }
    if (cache.dir.empty())
        return report(Status::invalid_argument("precompute needs a cache folder (not --no-cache)"));
    StageTimings timings;
    atmosphere::AtmosphereLuts luts;
    atmosphere::CacheOutcome outcome;
    {
        ScopedTimer t(&timings, "precompute");
        atmosphere::CacheSettings c = cache;
        c.read = !o.force;
        const Status s = atmosphere::get_luts(luts, settings, c, ctx,
                                              progress_display(o.common.quiet), &outcome);
        if (int rc = report(s)) return rc;
    }
    if (!outcome.loaded && !outcome.saved)
        return report(Status::io_error(outcome.path + ": could not write the LUT cache"));
    std::printf("%s %s (%.0f ms)\n", outcome.loaded ? "up to date:" : "wrote", outcome.path.c_str(),
                timings.total_ms());
    // The cloud noise textures (clouds/noise.h), under the same rules.
    StageTimings noise_timings;
    clouds::NoiseTextures noise;
    clouds::NoiseCacheOutcome noise_outcome;
    {
        ScopedTimer t(&noise_timings, "noise");
        if (int rc = report(clouds::get_noise(noise, clouds::NoiseSettings{}, cache.dir, !o.force, true, ctx, &noise_outcome)))
            return rc;
    }
    if (!noise_outcome.loaded && !noise_outcome.saved)
        return report(Status::io_error(noise_outcome.path + ": could not write the cloud-noise cache"));
    std::printf("%s %s (%.0f ms)\n", noise_outcome.loaded ? "up to date:" : "wrote", noise_outcome.path.c_str(),
                noise_timings.total_ms());
    return kExitOk;
}

}  // namespace

RunFn add_precompute_command(CLI::App& app) {
    auto o = std::make_shared<PrecomputeOptions>();
    CLI::App* cmd = app.add_subcommand(
        "precompute", "Precompute the atmosphere LUTs and the cloud noise into the cache and print the files' paths");
    cmd->add_flag("--force", o->force, "Recompute even when a valid cache file exists");
    cmd->add_flag("--dump-settings", o->dump_settings,
                  "Print the atmosphere settings as JSON (a template for --atmosphere) and exit");
    add_atmosphere_options(*cmd, o->atmosphere);
    add_common_options(*cmd, o->common);
    return [o] { return run_precompute(*o); };
}

}  // namespace sunshift::cli
