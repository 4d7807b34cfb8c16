// Pass sky_render (paper 5.1): the clear sky for the new sun through the photo's camera, from
// the precomputed atmosphere (Bruneton-style LUTs, atmosphere/), in photo units (x the plan's
// exposure e = mean photo sky luminance / mean rendered sky luminance at the original sun).
//   reads  plan: camera, exposure, atmosphere; sun1 (sun_placement)
//   writes buf.sky_half (1/2 size, the frame's sky), buf.sky_small (1/4 size, for the
//          transfer, like the plan's cr0), half_x/half_y (bilinear taps onto the frame)
//   layers sky_render (the half-size render expanded), sky_render_original (the plan's cr0)
//
// Half size loses almost nothing: each pixel of a render is itself a bilinear lookup in one
// 128 x 128 sky-view table (about 1.4 degrees a cell in azimuth; a frame pixel is 0.05-0.1
// degree). What it does soften is the render's hard edge at the geometric horizon (sky above,
// ground below), over one full-size pixel; the photo's own horizon covers it. The 1/4-size
// render is made like the plan's original one, so an unmoved sun gives a transfer ratio of
// exactly 1.
#include <sunshift/atmosphere/render.h>

#include "imaging/filters.h"
#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class SkyRenderPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Sky (new sun)",
                                "5.1 (precomputed atmospheric scattering)",
                                {{"plan.camera", Varies::photo},
                                 {"plan.exposure", Varies::photo},
                                 {"sun1", Varies::sun},
                                 {"settings.sky", Varies::settings}},
                                {"buf.sky_half", "buf.sky_small", "half_x", "half_y"},
                                {"sky_render", "sky_render_original"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        constexpr int kSmall = RelightPlan::Data::kSmallFactor;
        ImageF& cr1 = f.buf.sky_half;
        ImageF& cr1_small = f.buf.sky_small;
        atmosphere::SkyRenderSettings rs;
        rs.width = (f.w + 1) / 2;
        rs.height = (f.h + 1) / 2;
        rs.projection = atmosphere::Projection::pinhole;
        rs.camera = p.camera_settings;
        rs.altitude_m = f.settings.sky.altitude_m;
        rs.sun_disk = false;
        rs.sun_elevation_deg = f.el1;
        rs.sun_azimuth_deg = f.az1;
        const atmosphere::SkyViewTable table(*p.sky, p.camera_pos, f.sun1, 128, 128, f.ctx);
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr1, *p.sky, rs, f.ctx, &table));
        atmosphere::SkyRenderSettings rs_small = rs;
        rs_small.width = (f.w + kSmall - 1) / kSmall;
        rs_small.height = (f.h + kSmall - 1) / kSmall;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr1_small, *p.sky, rs_small, f.ctx, &table));
        const float e = float(p.exposure);
        for (float& v : cr1.data()) v *= e;
        for (float& v : cr1_small.data()) v *= e;
        f.half_x.emplace(f.w, cr1.width());
        f.half_y.emplace(f.h, cr1.height());
        if (f.keep_aovs()) {
            f.publish("sky_render_original", imaging::upsample(p.cr0, f.w, f.h, f.ctx));
            f.publish("sky_render", imaging::pyramid_expand(cr1, f.w, f.h, f.ctx));
        }
        return Status::ok();
    }
};

}  // namespace

const Pass& sky_render() {
    static const SkyRenderPass k;
    return k;
}

}  // namespace sunshift::render::passes
