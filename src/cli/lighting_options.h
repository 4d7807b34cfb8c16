// CLI options of the lighting effects (render, and what renders frames): --shadows, --shafts,
// --flare, --effects all|none and their parameters.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/lighting/settings.h>

namespace sunshift::cli {

struct LightingOptions {
    std::string effects = "none";  ///< --effects all|none: the base the flags below change
    bool shadows = false, shafts = false, flare = false;           ///< --shadows ...
    bool no_shadows = false, no_shafts = false, no_flare = false;  ///< --no-shadows ...
};

void add_lighting_options(CLI::App& cmd, LightingOptions& o, lighting::LightingSettings& s);

/// The effects from --effects and the flags (a flag wins over --effects), then validate.
Status resolve_lighting(const LightingOptions& o, lighting::LightingSettings& s);

}  // namespace sunshift::cli
