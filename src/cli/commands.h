// Registration of the sunshift commands. Each command adds its subcommand and options to
// the app and returns the function that runs it after parsing.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/analysis/settings.h>

namespace sunshift::cli {

using RunFn = std::function<int()>;

/// `sunshift info IMAGE`: header, EXIF and pixel statistics.
RunFn add_info_command(CLI::App& app);
/// `sunshift convert IN -o OUT`: decode, expose, encode.
RunFn add_convert_command(CLI::App& app, const std::string& command_line);
/// `sunshift sky -o OUT`: render the sky with no photo.
RunFn add_sky_command(CLI::App& app, const std::string& command_line);
/// The sun flags shared by analyze and render: --sun X,Y (a click) or --no-sun.
Status sun_flags(const std::string& click, bool no_sun, analysis::SunSettings& sun);

/// `sunshift analyze PHOTO -o SCENE`: analyse a photo into a scene bundle.
RunFn add_analyze_command(CLI::App& app);
/// `sunshift render INPUT -o OUT`: relight a photo or bundle for a new sun.
RunFn add_render_command(CLI::App& app, const std::string& command_line);
/// `sunshift evaluate GT_DIR`: score the analysis against ground truth.
RunFn add_evaluate_command(CLI::App& app);
/// `sunshift edit PHOTO|SCENE`: the interactive editor (needs a display).
RunFn add_edit_command(CLI::App& app);
/// `sunshift sequence INPUT --frames A-B -o PATTERN`: a time-lapse as frame jobs.
RunFn add_sequence_command(CLI::App& app);
/// `sunshift encode PATTERN OUT.mp4`: frames into a video.
RunFn add_encode_command(CLI::App& app);
/// `sunshift sun --lat --lon --at`: the solar position (NREL SPA).
RunFn add_sun_command(CLI::App& app);
/// `sunshift passes`: the passes of a relit frame, in order.
RunFn add_passes_command(CLI::App& app);
/// `sunshift precompute`: fill the atmosphere LUT cache.
RunFn add_precompute_command(CLI::App& app);

}  // namespace sunshift::cli
