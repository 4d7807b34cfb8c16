// Lighting options (lighting_options.h).
#include "lighting_options.h"

namespace sunshift::cli {

void add_lighting_options(CLI::App& cmd, LightingOptions& o, lighting::LightingSettings& s) {
    cmd.add_option("--effects", o.effects,
                   "Lighting effects: all (shadows, light shafts, lens flare) or none; --shadows, --shafts, "
                   "--flare and their --no- forms change single ones")
        ->capture_default_str()
        ->check(CLI::IsMember({"all", "none"}));
    cmd.add_flag("--shadows", o.shadows,
                 "Shadows of the scene (its depth map as a mesh, shadow-mapped) and of the clouds on the "
                 "foreground; the photo's shadows at its own sun are lifted where the new sun lights them");
    cmd.add_flag("--no-shadows", o.no_shadows, "No shadows (with --effects all)");
    cmd.add_flag("--shafts", o.shafts,
                 "Light shafts: the sky's in-scatter lost in the shadows of the terrain and the clouds (the "
                 "halo of a sun behind a ridge dims)");
    cmd.add_flag("--no-shafts", o.no_shafts, "No light shafts (with --effects all)");
    cmd.add_flag("--flare", o.flare, "Lens flare of the new sun (none when it is hidden)");
    cmd.add_flag("--no-flare", o.no_flare, "No lens flare (with --effects all)");
    cmd.add_option("--shadow-map", s.shadow.map_size, "Shadow map texels along its long side")
        ->capture_default_str()
        ->check(CLI::Range(64, 8192));
    cmd.add_option("--shadow-bias", s.shadow.bias_texels,
                   "Constant shadow depth bias in texels (more: no acne, but shadows detach from their casters)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 64.0));
    cmd.add_option("--shadow-pcf", s.shadow.pcf_radius, "Shadow filter radius in texels (0: hard)")
        ->capture_default_str()
        ->check(CLI::Range(0, 3));
    cmd.add_option("--shaft-steps", s.shaft.steps, "Light-shaft visibility tests along each view ray")
        ->capture_default_str()
        ->check(CLI::Range(4, 256));
    cmd.add_option("--shaft-scale", s.shaft.scale,
                   "One light-shaft ray per N x N pixels, depth-aware upsample; 0: 4 in a full frame")
        ->capture_default_str()
        ->check(CLI::Range(0, 8));
    cmd.add_option("--flare-strength", s.lens.strength, "Lens flare strength")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 10.0));
    cmd.add_option("--flare-ghosts", s.lens.ghosts, "Lens flare ghosts")->capture_default_str()->check(CLI::Range(0, 16));
    cmd.add_option("--flare-blades", s.lens.blades,
                   "Aperture blades: ghost polygon sides and starburst spikes (0: round, no star)")
        ->capture_default_str()
        ->check(CLI::Range(0, 16));
    cmd.add_option("--flare-halo", s.lens.halo, "Lens flare halo ring strength")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 10.0));
    cmd.add_option("--flare-star", s.lens.star, "Lens flare starburst strength")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 10.0));
}

Status resolve_lighting(const LightingOptions& o, lighting::LightingSettings& s) {
    const bool all = o.effects == "all";
    if ((o.shadows && o.no_shadows) || (o.shafts && o.no_shafts) || (o.flare && o.no_flare))
        return Status::invalid_argument("--shadows, --shafts or --flare given with its --no- form");
    s.shadows = (all || o.shadows) && !o.no_shadows;
    s.shafts = (all || o.shafts) && !o.no_shafts;
    s.flare = (all || o.flare) && !o.no_flare;
    return lighting::validate(s);
}

}  // namespace sunshift::cli
