// Pass blend (paper 6.3): Burt & Adelson's Laplacian blend of the sky layer over the
// foreground layer, each band weighted by the soft sky alpha's Gaussian pyramid (the plan's,
// up to 4 levels, imaging/pyramid.h blend_levels), in the compressed domain c = x / (1 + x):
// a sky tens of times brighter than the ground (near a low sun) leaked into the foreground
// as a bright fog around every skyline through the pyramid's bands.
//     out = c(fg) + collapse(alpha_l (G_l(d) - EXPAND G_l+1(d))),   d = c(sky) - c(fg).
// settings.blend.levels bands are used (counted at the photo's full size; a reduced frame
// has log2(scale) fewer, as the plan's pyramid): 1, the default, is the soft alpha alone,
// out = c(fg) + alpha d. Around a thing thinner than 2^levels pixels the coarse weights are
// ~0.5 on both sides, so the sky there takes half the foreground's low frequencies and the
// thing half the sky's: at a low sun, palm crowns, branches and cranes became blurred dark
// blobs in a bright sky (render/settings.h BlendSettings).
// Fused for speed: this pass pulls the sky and foreground rows (RowLayers of sky_layer and
// foreground) and compresses and differences them in the same pass over the frame, so neither
// layer is stored (at 1210 x 907 a stored layer costs ~13 MB written and read back; the fused
// loop made the frame 84 -> 69-77 ms in the A/B of afd3435).
//   reads  sky and foreground rows; plan: alpha_pyramid; settings.blend
//   writes frame.hdr (compressed blend), buf.layer_b = c(fg), buf.pyramid, buf.collapse
//   layers sky, foreground (the rows as pulled), sky_alpha (the scene's)
#include <algorithm>
#include <vector>

#include "imaging/filters.h"
#include "imaging/pyramid.h"
#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class BlendPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Laplacian blend",
                                "6.3 (Laplacian blending)",
                                {{"plan.alpha_pyramid", Varies::photo}, {"sky", Varies::sun}, {"foreground", Varies::sun}},
                                {"frame.hdr (compressed)", "buf.layer_b", "buf.pyramid"},
                                {"sky", "foreground", "sky_alpha"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const int w = f.w, h = f.h;
        ImageF& b = f.buf.layer_b;
        if (f.buf.pyramid.empty()) f.buf.pyramid.resize(1);
        ImageF& d = f.buf.pyramid[0];
        imaging::ensure_size(b, w, h, 3);
        imaging::ensure_size(d, w, h, 3);
        ImageF sky_aov, fg_aov;
        if (f.keep_aovs()) {
            sky_aov = ImageF::uninitialized(w, h, 3);
            fg_aov = ImageF::uninitialized(w, h, 3);
        }
        const RowLayer& sky = *f.sky;
        const RowLayer& fgl = *f.foreground;
        {
            ScopedTimer tm(f.timings, "sky + foreground rows");
            // Row by row in stages: the per-pixel sky (bilinear fetches), the foreground, then
            // the compression as flat loops over 3w floats that the compiler vectorises.
            imaging::parallel_ranges(h, f.ctx, [&](int y0, int y1) {
                std::vector<float> sk(std::size_t(3 * w)), fg(std::size_t(3 * w));
                std::vector<float> sky_scratch(sky.scratch_floats()), fg_scratch(fgl.scratch_floats());
                for (int y = y0; y < y1; ++y) {
                    sky.row(y, 0, w, sky_scratch.data(), sk.data());
                    fgl.row(y, 0, w, fg_scratch.data(), fg.data());
                    if (f.keep_aovs()) {
                        std::copy(sk.begin(), sk.end(), sky_aov.row(y));
                        std::copy(fg.begin(), fg.end(), fg_aov.row(y));
                    }
                    float* pb = b.row(y);
                    float* pd = d.row(y);
                    const float* psk = sk.data();
                    const float* pfg = fg.data();
                    for (int i = 0; i < 3 * w; ++i) {
                        const float a = std::max(psk[i], 0.0f), fv = std::max(pfg[i], 0.0f);
                        const float cf = fv / (1.0f + fv);
                        pb[i] = cf;
                        pd[i] = a / (1.0f + a) - cf;
                    }
                }
            });
        }
        {
            ScopedTimer tm(f.timings, "pyramid");
            const int levels = std::clamp(f.settings.blend.levels - blend_level_drop(f.plan.scale), 1,
                                          int(f.plan.alpha_pyramid.size()));
            imaging::gaussian_pyramid(f.buf.pyramid, levels, f.buf.reduce_tmp, f.ctx);
            imaging::collapse_blend(f.buf.pyramid, f.plan.alpha_pyramid, b, f.buf.collapse, f.ctx);
            f.frame.hdr = std::move(f.buf.collapse[0]);
        }
        if (f.keep_aovs()) {
            f.publish(sky.name(), std::move(sky_aov));
            f.publish(fgl.name(), std::move(fg_aov));
            f.publish("sky_alpha", f.plan.scene->sky_alpha);
        }
        return Status::ok();
    }
};

}  // namespace

const Pass& blend() {
    static const BlendPass k;
    return k;
}

}  // namespace sunshift::render::passes
