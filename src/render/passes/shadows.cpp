// Pass shadows (paper 5.3, 7.4; include/sunshift/lighting/): the shadow maps at the new sun
// and, with --shadows, the sun's visibility at every foreground pixel.
//   terrain  the orthographic shadow map of the reconstructed depth grid (shadow_map.h),
//            made for shadows and for the shafts;
//   clouds   the clouds' shadow map (cloud_shadow.h) of the frame's cloud layer (what the
//            clouds pass marches: the photo's clouds in keep and paper, the added ones, the
//            procedural ones), when there is one;
//   V1(x)    = terrain PCF x cloud transmittance at the pixel's surface point.
// The foreground pass then lights each pixel by its own sun and sky parts (foreground.cpp):
//   g(x) = (D1 V1(x) + K1) / (D0 V0(x) + K0)   per channel,
// D the direct sun and K the sky light on the foreground's surfaces (plan.cpp surface_light),
// V0 the plan's visibility at the original sun. A pixel shadowed then and lit now gains the
// sun part (up to max_gain over a pixel lit at both), one lit then and shadowed now loses
// it, one shadowed at both takes K1 / K0, the sky's change only (never darkened twice: the
// photo already shows that shadow). An unmoved sun takes V1 = V0: g = 1 exactly. V0 is
// the shadow map's at the photo's own sun; a guessed or default original sun gives every
// pixel the disc's visible fraction instead (plan/lighting.cpp: its shadows would be invented).
//   reads  plan: geometry, visibility0, the cloud layer; sun1
//   writes shadow1, cloud_shadow1, buf.visibility, shadows
//   layers shadow (V1), shadow_original (V0)
#include <optional>

#include <sunshift/core/timer.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"
#include "render/plan/lighting.h"

namespace sunshift::render::passes {
namespace {

class ShadowsPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Shadows",
                                "5.3 (shadow mapping from the refined depth, cloud shadows); existing shadows: beyond "
                                "the paper (its limitation 7.8)",
                                {{"plan.geometry", Varies::photo},
                                 {"plan.visibility0", Varies::photo},
                                 {"plan.cloud_layer", Varies::photo},
                                 {"sun1", Varies::sun},
                                 {"settings.lighting.shadow", Varies::settings}},
                                {"shadow1", "cloud_shadow1", "buf.visibility"},
                                {"shadow", "shadow_original"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        f.shadows = false;
        f.shadow1.reset();
        f.cloud_shadow1.reset();
        if (!p.lighting_shadows && !p.lighting_shafts) return Status::ok();
        // An unmoved sun: the original sun's visibility as it is (and no shafts to change).
        if (f.angle_deg < 1e-9) {
            if (p.lighting_shadows) {
                f.buf.visibility = p.visibility0;
                f.shadows = true;
            }
            return Status::ok();
        }
        const lighting::LightingSettings ls = lighting_at_scale(f.settings.lighting, f.scale());
        {
            ScopedTimer tm(f.timings, "shadow map");
            f.shadow1.emplace(p.geometry, f.sun1, ls.shadow, f.ctx, std::move(f.buf.shadow_storage));
        }
        const CloudCasters casters(p, f.settings);
        if (!casters.list.empty()) {
            ScopedTimer tm(f.timings, "cloud shadow map");
            f.cloud_shadow1.emplace(casters.list, f.sun1, cloud_fit_points(p), p.sky->luts().model.bottom_radius,
                                    f.settings.sky.altitude_m, ls.shadow, f.ctx);
        }
        if (!p.lighting_shadows) return Status::ok();
        {
            ScopedTimer tm(f.timings, "lookups");
            sun_visibility(p, &*f.shadow1, f.cloud_shadow1 ? &*f.cloud_shadow1 : nullptr, f.ctx, f.buf.visibility,
                           f.buf.visibility_raw, f.buf.visibility_tmp);
        }
        f.shadows = true;
        f.frame.shadow_triangles = f.shadow1->triangles();
        if (f.keep_aovs()) {
            f.publish("shadow", f.buf.visibility);
            f.publish("shadow_original", p.visibility0);
        }
        return Status::ok();
    }
};

}  // namespace

const Pass& shadows() {
    static const ShadowsPass k;
    return k;
}

}  // namespace sunshift::render::passes
