// Settings of the lighting effects (paper 5.3 and 7.4; include/sunshift/lighting/): shadows
// from the scene's depth, cloud shadows, light shafts and the lens flare. Every field has its
// unit and range; validate() names the one it refuses.
#pragma once

#include <sunshift/core/status.h>

namespace sunshift::lighting {

/// The shadow map (shadow_map.h): an orthographic depth buffer seen from the sun.
struct ShadowSettings {
    int map_size = 2048;  ///< texels along the map's long side, [64, 8192]
    /// The depth grid is rasterised as a mesh of one vertex every `grid_step` frame pixels
    /// (3: a ninth of the vertices of a per-pixel mesh, 245 K triangles at 1210 x 907; the
    /// classical depth is smooth at that scale), [1, 8].
    int grid_step = 3;
    /// Triangles seen edge-on by the camera, |n . view| below this, are depth
    /// discontinuities (the "curtain" between a ridge and what is behind it, or flat ground
    /// at grazing view, which casts nothing) and are not rasterised, [0, 0.5].
    double edge_cos = 0.08;
    /// Depth bias written into the map, in texels of depth: constant + slope x the
    /// triangle's depth slope (texels of depth per texel), at most max_slope_bias. Too little:
    /// acne (a surface shadows itself in stripes); too much: peter-panning (a shadow starts
    /// detached from its caster). [0, 64] each.
    double bias_texels = 1.5, slope_bias = 1.5, max_slope_bias = 16.0;
    /// Percentage-closer filtering: (2 r + 1)^2 bilinear comparison taps (r = 1: 3 x 3 taps
    /// spanning 4 x 4 texels with tent weights), [0, 3].
    int pcf_radius = 1;
    /// A pixel shadowed at the original sun and lit at the new one gains at most this factor
    /// ((sun + sky) / sky irradiance is ~5-10 at noon: the photo's shadow holds noise and
    /// its colour is the sky's), [1, 50].
    double max_gain = 6.0;
    /// The clouds' shadow map (cloud_shadow.h): texels along its long side [16, 1024], march
    /// steps along each sun ray through the cloud layer [4, 256], and the longest path
    /// marched in the layer [1000, 200000] m (a sun near the horizon crosses 80 km of it).
    int cloud_map_size = 160;
    int cloud_steps = 32;
    double cloud_max_path_m = 40000.0;
};

/// Light shafts (shafts): the in-scatter lost where the view ray crosses shadow.
struct ShaftSettings {
    int steps = 32;  ///< visibility tests along each view ray, log-spaced, [4, 256]
    /// One ray per `scale` x `scale` frame pixels with a depth-aware upsample; 0 chooses (4 in
    /// a full frame, 4 / quality scale in a reduced one: the same rays per photo pixel). [0, 8]
    int scale = 0;
    double near_m = 20.0;  ///< the first test's distance, [1, 1000] m
    /// The darkest a shaft makes the sky: at most this fraction of its in-scatter goes (the
    /// atmosphere's multiple scattering lights the shadowed air as well), [0, 0.99].
    double max_loss = 0.6;
    /// The original sun's shafts are divided out of the photo (the photo already has them):
    /// the sky gains at most 1 / min_keep where the new sun lights what the old one left in
    /// shadow, [0.05, 1].
    double min_keep = 0.5;
};

/// The lens flare (flare.h): ghosts along the line from the sun through the image centre, a
/// halo ring and a starburst, drawn over the tone-mapped frame.
struct FlareSettings {
    double strength = 1.0;  ///< scale of everything, [0, 10]
    int ghosts = 6;         ///< ghost count, [0, 16]
    int blades = 6;         ///< aperture blades: ghost polygon sides and 2 x blades star rays (0: round, no star), [0, 16]
    double halo = 1.0;      ///< halo ring strength, [0, 10]
    double star = 1.0;      ///< starburst strength, [0, 10]
    double ghost_strength = 1.0;  ///< [0, 10]
};

struct LightingSettings {
    bool shadows = false;  ///< shadows of the scene and the clouds on the foreground
    bool shafts = false;   ///< light shafts in the sky (and the terrain-shadowed halo)
    bool flare = false;    ///< lens flare
    ShadowSettings shadow;
    ShaftSettings shaft;
    FlareSettings lens;
};

Status validate(const LightingSettings& settings);

}  // namespace sunshift::lighting
