// Internal: the lighting effects' per-photo part (plan) and the pieces the shadows and shafts
// passes share with it, so that the original and the new sun go through the same code (an
// unmoved sun then changes nothing, bit for bit).
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include <sunshift/clouds/march.h>
#include <sunshift/lighting/cloud_shadow.h>
#include <sunshift/lighting/shadow_map.h>

#include "render/plan/plan.h"

namespace sunshift::render {

/// The clouds of the frame as the light sees them (what casts cloud shadows), by cloud mode:
/// keep, paper: the photo's clouds (the structureless slab, or the volume for paper, where
/// the light coverage says: the soft mask projected along the view rays); add: those and the
/// added clouds (painted or procedural); procedural: the procedural clouds; remove, off: none.
/// The photo's and the painted clouds exist only inside the frame: a sun ray that meets the
/// cloud layer where the camera does not see it (a sun behind the camera) meets no cloud.
struct CloudCasters {
    std::optional<clouds::CloudVolume> slab, volume;
    std::optional<clouds::CoverageField> photo, added;
    std::vector<lighting::CloudCaster> list;
    CloudCasters(const RelightPlan::Data& p, const RelightSettings& s);
    CloudCasters(const CloudCasters&) = delete;
    CloudCasters& operator=(const CloudCasters&) = delete;
};

/// The lighting settings a frame of quality scale `scale` uses (the plan and the passes alike,
/// so the original and the new sun's maps agree): at 2 and 4 (the preview) the shadow map has
/// 1/scale of the texels a side (at least 256), the clouds' map and the shafts half the
/// samples: a quarter frame's pixels are 4 times wider, so are the features worth resolving.
lighting::LightingSettings lighting_at_scale(const lighting::LightingSettings& settings, int scale);

/// The points the clouds' shadow map must cover: every 8th surface point each way, the
/// camera, and the ends of the view rays of a 9 x 9 grid over the frame at the shafts' reach.
std::vector<glm::vec3> cloud_fit_points(const RelightPlan::Data& p);

/// Sun visibility per frame pixel: terrain shadow (PCF) x cloud transmittance at the pixel's
/// surface point; pixels without a surface (sky, the soft edge, a silhouette's top two rows,
/// the depth prior's cap at 0.9 max_distance and beyond, the band within 1 degree under the
/// horizon) take the value of the
/// nearest surface pixel below them in their column (above, if none is below), or 1; then a
/// box of radius h / 300 (a thin band of wrong depth lit differently drew a line).
/// Into `out` (resized to the frame, its memory reused, as the scratch `raw` and `tmp`'s).
void sun_visibility(const RelightPlan::Data& p, const lighting::ShadowMap* terrain,
                    const lighting::CloudShadowMap* clouds, const ExecContext& ctx, ImageF& out, ImageF& raw,
                    ImageF& tmp);

/// Light shafts at the nodes of the plan's shaft grid (one per shaft_step x shaft_step frame
/// pixels, at the block's centre), 3 channels: the fraction of the sky's in-scatter that
/// stays, 1 - min(max_loss, L / S), L = sum_i (1 - V(t_i)) (S(t_{i+1}) - S(t_i)) over
/// `steps` log-spaced segments of the view ray from near_m to the shafts' reach (or the depth
/// prior's ground plane, for a ray looking down), S(t) the atmosphere's in-scatter from the camera to distance t for
/// `sun`, V the visibility of the segment's jittered point (terrain map, unfiltered, x cloud
/// transmittance); 1 for foreground nodes. Bruneton's light shafts drop the in-scatter of the
/// shadowed segment the same way (single and multiple scattering together).
ImageF shaft_keep(const RelightPlan::Data& p, const glm::dvec3& sun, const lighting::ShadowMap* terrain,
                  const lighting::CloudShadowMap* clouds, const lighting::ShaftSettings& settings,
                  std::uint64_t seed, std::uint32_t frame, const ExecContext& ctx);

/// The shadows' correction of a foreground pixel's gain, one channel (shadows.cpp): its own sun
/// and sky light, new over original, (d1 v1 + k1) / (d0 v0 + k0), against the global gain's
/// model (every pixel lit by the visible fraction of the disc), times `inv_global` = (d0 vis0
/// + k0) / (d1 vis1 + k1), in [0, max_k]. d the direct sun, k the sky light on the
/// foreground's surfaces, v the pixel's visibility toward each sun.
inline float shadow_gain_factor(float d0, float k0, float d1, float k1, float v0, float v1, float inv_global, float max_k) {
    const float num = d1 * v1 + k1, den = d0 * v0 + k0;
    return den > 0.0f ? std::clamp(num / den * inv_global, 0.0f, max_k) : 1.0f;
}

/// The share of frame pixel (x, y)'s cloud cover that is not the photo sun's halo (plan
/// cloud_split; 1 without a halo).
float halo_free(const RelightPlan::Data& p, int x, int y);

/// The plan's caster_cover (plan.h): the light cover less the photo sun's halo.
void plan_caster_cover(RelightPlan::Data& p);

/// The lighting part of the plan (shadows, shafts at the original sun), when enabled.
Status plan_lighting(RelightPlan::Data& p, const RelightSettings& settings, const ExecContext& ctx,
                     StageTimings* timings);

}  // namespace sunshift::render
