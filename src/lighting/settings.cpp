// Range checks of the lighting settings (include/sunshift/lighting/settings.h).
#include <sunshift/lighting/settings.h>

#include <cmath>
#include <string>

namespace sunshift::lighting {
namespace {
bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
}  // namespace

Status validate(const LightingSettings& l) {
    const ShadowSettings& s = l.shadow;
    if (s.map_size < 64 || s.map_size > 8192) return Status::invalid_argument("--shadow-map must be in [64, 8192]");
    if (s.grid_step < 1 || s.grid_step > 8) return Status::invalid_argument("shadow grid step must be in [1, 8]");
    if (!in(s.edge_cos, 0, 0.5)) return Status::invalid_argument("shadow edge cosine must be in [0, 0.5]");
    if (!in(s.bias_texels, 0, 64) || !in(s.slope_bias, 0, 64) || !in(s.max_slope_bias, 0, 64))
        return Status::invalid_argument("--shadow-bias values must be in [0, 64] texels");
    if (s.pcf_radius < 0 || s.pcf_radius > 3) return Status::invalid_argument("--shadow-pcf must be in [0, 3]");
    if (!in(s.max_gain, 1, 50)) return Status::invalid_argument("shadow max gain must be in [1, 50]");
    if (s.cloud_map_size < 16 || s.cloud_map_size > 1024)
        return Status::invalid_argument("cloud shadow map size must be in [16, 1024]");
    if (s.cloud_steps < 4 || s.cloud_steps > 256) return Status::invalid_argument("cloud shadow steps must be in [4, 256]");
    if (!in(s.cloud_max_path_m, 1000, 200000)) return Status::invalid_argument("cloud shadow path must be in [1000, 200000] m");
    const ShaftSettings& t = l.shaft;
    if (t.steps < 4 || t.steps > 256) return Status::invalid_argument("--shaft-steps must be in [4, 256]");
    if (t.scale < 0 || t.scale > 8) return Status::invalid_argument("--shaft-scale must be in [0, 8]");
    if (!in(t.near_m, 1, 1000)) return Status::invalid_argument("shaft near distance must be in [1, 1000] m");
    if (!in(t.max_loss, 0, 0.99)) return Status::invalid_argument("shaft max loss must be in [0, 0.99]");
    if (!in(t.min_keep, 0.05, 1)) return Status::invalid_argument("shaft min keep must be in [0.05, 1]");
    const FlareSettings& f = l.lens;
    if (!in(f.strength, 0, 10)) return Status::invalid_argument("--flare-strength must be in [0, 10]");
    if (f.ghosts < 0 || f.ghosts > 16) return Status::invalid_argument("--flare-ghosts must be in [0, 16]");
    if (f.blades < 0 || f.blades > 16 || f.blades == 1 || f.blades == 2)
        return Status::invalid_argument("--flare-blades must be 0 (round) or in [3, 16]");
    if (!in(f.halo, 0, 10) || !in(f.star, 0, 10) || !in(f.ghost_strength, 0, 10))
        return Status::invalid_argument("flare halo, star and ghost strengths must be in [0, 10]");
    return Status::ok();
}

}  // namespace sunshift::lighting
