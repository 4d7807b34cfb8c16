// CLI options of the analysis, shared by `analyze` and by `render` with a photo input (which
// analyses it inline): sun, horizon, field of view, sky, clouds, depth and the photo size
// limit.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/analysis/scene.h>
#include <sunshift/analysis/settings.h>
#include <sunshift/core/status.h>
#include <sunshift/io/image_io.h>

namespace sunshift::cli {

struct AnalysisOptions {
    std::string sun;        ///< "X,Y"
    bool no_sun = false;
    std::string horizon;    ///< "x1,y1,x2,y2"
    double horizon_angle = 0.0;
    double horizon_height = 0.0;
    bool angle_given = false, height_given = false;
    double vfov = 0.0;
    bool vfov_given = false;
    bool no_refine = false, no_extend = false, no_path = false, no_haze = false, no_land = false, no_ghosts = false;
    double cloud_threshold = 0.0;
    bool cloud_threshold_given = false;
    bool no_cloud_texture = false;
    bool no_cloud_shade = false;
    std::string depth_kind;
    io::ReadSettings read;
    analysis::AnalysisSettings settings;
};

/// Register the options on `cmd`; `o` must outlive the parse (it is captured).
void add_analysis_options(CLI::App& cmd, AnalysisOptions& o);

/// Whether any of those options was given on `cmd`'s command line.
bool analysis_options_given(const CLI::App& cmd);

/// Turn the parsed options into `o.settings` and validate them; invalid_argument names the
/// flag.
Status resolve_analysis(AnalysisOptions& o);

/// When no sun was found automatically but a well-shaped bright blob was (shape score at
/// least 0.5) whose glow could not be tested (falloff 0: branches or the frame hide the sky
/// around it): a line asking for --sun; else empty.
std::string sun_candidate_hint(const analysis::SunObservation& sun);

}  // namespace sunshift::cli
