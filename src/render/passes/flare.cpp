// Pass flare (paper 7.4's sun-flare; include/sunshift/lighting/flare.h has the model): the
// lens flare of the new sun over the tone-mapped frame, with --flare.
//   visible     the new disc's visible fraction vis1 (sky alpha over the disc x the clouds'
//               transmittance toward the sun; a sun below the horizon or behind the
//               foreground: 0, so no flare);
//   brightness  clamp(log10(L_sun / L_sky) / 5, 0, 1), L_sun the disc's luminance (the
//               atmosphere's transmitted sun), L_sky the mean luminance of the new sky render;
//   colour      the disc's radiance.
// The photo's own flare: its glare (the clipped disc, the veil over sky and foreground) is
// taken out when the sun moves (plan glare and glare_foreground, the sky_layer, foreground and
// glare passes); its ghosts are not found and stay where they were (see the README).
//   reads  frame.image (glare); sun1, vis1, el1; buf.sky_small; settings.lighting.lens
//   writes frame.image
//   layers flare (the flare alone, over black)
#include <algorithm>
#include <cmath>

#include <sunshift/lighting/flare.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class FlarePass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Lens flare",
                                "7.4 (sun flare)",
                                {{"frame.image", Varies::sun},
                                 {"sun1", Varies::sun},
                                 {"vis1", Varies::sun},
                                 {"buf.sky_small", Varies::sun},
                                 {"settings.lighting.lens", Varies::settings}},
                                {"frame.image"},
                                {"flare"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        if (!f.settings.lighting.flare) return Status::ok();
        lighting::FlareInput in;
        if (!p.camera.project(f.sun1, in.sun_x, in.sun_y)) return Status::ok();  // behind the camera
        const atmosphere::Rgb l = p.sky->sun_radiance(p.camera_pos, f.sun1, f.sun1, 1.0);
        for (int c = 0; c < 3; ++c) in.colour[c] = float(l[c]);
        in.visible = f.vis1;
        // The sky's mean luminance (photo units) against the disc's.
        const ImageF& sky = f.buf.sky_small;
        double sum = 0;
        for (int y = 0; y < sky.height(); ++y)
            for (int x = 0; x < sky.width(); ++x) {
                const float* q = sky.pixel(x, y);
                sum += 0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2];
            }
        const double l_sky = sky.empty() ? 0.0 : sum / (double(sky.width()) * sky.height());
        const double l_sun = p.exposure * luminance_of(l);
        in.brightness = l_sky > 0 && l_sun > 0 ? std::clamp(std::log10(l_sun / l_sky) / 5.0, 0.0, 1.0) : 0.0;
        f.frame.flare_weight = lighting::add_flare(f.frame.image, in, f.settings.lighting.lens, f.ctx);
        if (f.keep_aovs()) {
            ImageF layer(f.w, f.h, 3, 0.0f);
            lighting::add_flare(layer, in, f.settings.lighting.lens, f.ctx);
            f.publish("flare", std::move(layer));
        }
        return Status::ok();
    }
};

}  // namespace

const Pass& flare() {
    static const FlarePass k;
    return k;
}

}  // namespace sunshift::render::passes
