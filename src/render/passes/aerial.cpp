// Pass aerial (beyond the paper; the in-scattering L_ins of 5.1 between the camera and the
// ground): the haze in front of each foreground point for the new sun, on the plan's aerial
// grid (image nodes every 32 px x 12 log-spaced distances). The foreground pass takes the
// original sun's haze off each pixel and puts this one back. Only with
// settings.aerial.enabled and a depth map.
//   reads  plan: aerial_perspective, camera, atmosphere; sun1
//   writes aerial1
#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class AerialPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Aerial perspective",
                                "beyond the paper: 5.1's in-scattering between camera and ground",
                                {{"plan.aerial0", Varies::photo}, {"scene.depth", Varies::photo}, {"sun1", Varies::sun}},
                                {"aerial1"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        if (f.plan.aerial_perspective) f.aerial1 = aerial_grid(f.plan, f.sun1, f.ctx);
        return Status::ok();
    }
};

}  // namespace

const Pass& aerial() {
    static const AerialPass k;
    return k;
}

}  // namespace sunshift::render::passes
