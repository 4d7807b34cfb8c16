// CLI options of the volumetric clouds (render, and what renders frames): the mode, the
// painted coverage mask, the layer's geometry and sampling; and the noise textures through
// the cache beside the atmosphere tables.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/render/relight.h>

#include "atmosphere_options.h"

namespace sunshift::cli {

struct CloudOptions {
    std::string mask_file;  ///< --cloud-mask: painted coverage for --clouds add
    std::string wind;       ///< --wind X,Y metres
};

void add_cloud_options(CLI::App& cmd, CloudOptions& o, render::CloudSettings& s);

/// Fill the settings' parts the flags give as text, and the resources: the noise from the
/// cache (or generated and saved; nothing for --clouds off) and the mask (converted to one
/// channel, its luminance). `width` x `height` is the photo's size.
Status resolve_clouds(const CloudOptions& o, const AtmosphereOptions& atmosphere, int width, int height,
                      const ExecContext& ctx, render::CloudSettings& s, render::CloudResources& resources);

}  // namespace sunshift::cli
