// Pass transfer (paper 6.1): Reinhard et al.'s lαβ colour transfer f, which takes the sky
// rendered at the original sun onto the photo sky's statistics (the plan's), applied to the
// render for the new sun, and how far the sky moves from the photo's to the rendered one:
//     t = 1 - exp(-(angle / scale)^2)  (t = 1 with the transfer off).
//   reads  plan: f, f0 = f(cr0) on the coarse grid, alpha_small; buf.sky_small (sky_render);
//          angle_deg (sun_placement); settings.transfer
//   writes t, f1 = f(cr1) on the coarse grid, rp: per node the ratio R = f1 / f0 and the
//          paper's part P = (1 - t) f1 (6 channels), as the sky layer reads them
#include <cmath>

#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class TransferPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Colour transfer",
                                "6.1 (colour transfer, eq. 12)",
                                {{"plan.transfer", Varies::photo},
                                 {"plan.f0", Varies::photo},
                                 {"buf.sky_small", Varies::sun},
                                 {"angle_deg", Varies::sun},
                                 {"settings.transfer", Varies::settings}},
                                {"t", "transfer1", "f1", "rp"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        const TransferSettings& s = f.settings.transfer;
        f.t = s.enabled ? 1.0 - std::exp(-std::pow(f.angle_deg / s.scale_deg, 2.0)) : 1.0;
        f.frame.transfer_t = f.t;
        // f maps the render at the original sun onto the photo's sky statistics, scaling
        // deviations from the render's mean mu0 by k = sd_photo / sd_render (per lαβ
        // channel). The new render's own mean mu1 differs from mu0 by the sun's change; f
        // as it is scales that change by k as well, so a photo whose sky is nearly uniform
        // (k << 1: a dark dawn, an overcast) hardly brightens or reddens. "full" keeps k for
        // the deviations and passes the change of mean through:
        //     f1(x) = (x - mu1) k + mu_photo + (mu1 - mu0),
        // which is f itself at the original sun (mu1 = mu0).
        LabTransfer tf = p.transfer;
        if (s.shift == "full" && f.angle_deg >= 1e-9) {
            double mu1[3], sd1[3];
            lab_statistics(f.buf.sky_small, p.alpha_small, f.ctx, mu1, sd1);
            tf = p.transfer.shifted(mu1);
        }
        f.transfer1 = tf;
        f.f1 = transfer_grid(f.buf.sky_small, tf, f.w, f.h, f.ctx);
        if (f.f1.gw != p.f0.gw || f.f1.gh != p.f0.gh) return Status::internal("relight: transfer grids differ in size");

        // R and P per node (the sky layer's file comment has the formula). The 1e-4 keeps a
        // black render from dividing by zero; it is far below any sky in photo units.
        const float tf1 = float(f.t);
        CoarseGrid& rp = f.rp;
        rp.shift = f.f1.shift;
        rp.step = f.f1.step;
        rp.gw = f.f1.gw;
        rp.gh = f.f1.gh;
        rp.values = ImageF::uninitialized(rp.gw, rp.gh, 6);
        for (int j = 0; j < rp.gh; ++j)
            for (int i = 0; i < rp.gw; ++i) {
                const float* a0 = p.f0.values.pixel(i, j);
                const float* a1 = f.f1.values.pixel(i, j);
                float* o = rp.values.pixel(i, j);
                for (int c = 0; c < 3; ++c) {
                    o[c] = (a1[c] + 1e-4f) / (a0[c] + 1e-4f);
                    o[3 + c] = (1.0f - tf1) * a1[c];
                }
            }
        return Status::ok();
    }
};

}  // namespace

const Pass& transfer() {
    static const TransferPass k;
    return k;
}

}  // namespace sunshift::render::passes
