// Pass shafts (paper 5.3, 7.4: "for every pixel, we first march along the viewing ray and at
// every step we march along the sun direction"): light shafts, and the halo of a sun behind
// a ridge dimmed by the ridge's shadow in the air.
//
// The rendered sky is the in-scatter of a fully lit atmosphere. Where a view ray crosses the
// shadow of the terrain (the shadow map) or of the clouds (their shadow map, the march toward
// the sun tabulated per sun line), that stretch scatters no sunlight; plan/lighting.cpp
// shaft_keep gives, per node of a grid of shaft_step pixels, the fraction K of the sky's
// in-scatter that stays. The photo already holds its own sun's shafts, so the sky layer is
// scaled by
//     min(K1 / K0, 1 / min_keep)      (K >= 1 - max_loss > 0)
// (K0 the plan's, at the original sun: a sun that comes out from behind the ridge brightens
// the halo the ridge had dimmed; an unmoved sun changes nothing). Shafts radiate from the
// sun because the shadow volumes are cylinders along the sun's direction, which perspective
// draws converging on it; they go down to the horizon (the view ray and the sun may both be
// level: nothing in the march depends on the elevations). The nodes' ratios are smoothed by a
// 3 x 3 binomial over the sky nodes (the jitter's noise), then reach the pixels
// through a bilinear upsample weighted by how alike the node's and the pixel's sky alpha are
// (so a ridge's shaft does not bleed onto the ridge); foreground pixels keep 1 (the sky layer
// is what is scaled, and the blend uses it only above the skyline).
//   reads  plan: shaft_keep0, shaft_step, scene sky_alpha; shadow1, cloud_shadow1 (shadows);
//          sky (sky_layer); sun1
//   writes buf.shaft, shafts; sky (wrapped)
//   layers shafts (the factor)
#include <algorithm>
#include <memory>

#include <sunshift/core/parallel.h>
#include <sunshift/core/timer.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"
#include "render/plan/lighting.h"

namespace sunshift::render::passes {
namespace {

// The sky layer's rows times the shaft factor.
class ShaftedSky final : public RowLayer {
public:
    ShaftedSky(std::unique_ptr<RowLayer> inner, const ImageF& factor) : m_inner(std::move(inner)), m_factor(factor) {}
    const char* name() const override { return m_inner->name(); }
    std::size_t scratch_floats() const override { return m_inner->scratch_floats(); }
    void row(int y, int x0, int x1, float* scratch, float* out) const override {
        m_inner->row(y, x0, x1, scratch, out);
        const float* k = m_factor.row(y);
        for (int i = 3 * x0; i < 3 * x1; ++i) out[i] *= k[i];
    }

private:
    std::unique_ptr<RowLayer> m_inner;
    const ImageF& m_factor;
};

class ShaftsPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Light shafts",
                                "5.3, 7.4 (light shafts); the terrain-shadowed halo: beyond the paper",
                                {{"plan.shaft_keep0", Varies::photo},
                                 {"scene.sky_alpha", Varies::photo},
                                 {"shadow1", Varies::sun},
                                 {"cloud_shadow1", Varies::sun},
                                 {"sky", Varies::sun},
                                 {"settings.lighting.shaft", Varies::settings}},
                                {"buf.shaft", "sky"},
                                {"shafts"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        f.shafts = false;
        if (!p.lighting_shafts || !f.shadow1 || p.shaft_keep0.empty()) return Status::ok();
        const lighting::ShaftSettings st = lighting_at_scale(f.settings.lighting, f.scale()).shaft;
        ImageF keep1;
        {
            ScopedTimer tm(f.timings, "march");
            keep1 = shaft_keep(p, f.sun1, &*f.shadow1, f.cloud_shadow1 ? &*f.cloud_shadow1 : nullptr, st, f.ctx.seed(), 0,
                               f.ctx);
        }
        ScopedTimer tm(f.timings, "upsample");
        const int k = p.shaft_step, gw = keep1.width(), gh = keep1.height();
        const ImageF& alpha = p.scene->sky_alpha;
        const float min_keep = float(st.min_keep);
        ImageF ratio(gw, gh, 3, 1.0f);
        for (int j = 0; j < gh; ++j)
            for (int i = 0; i < gw; ++i)
                for (int c = 0; c < 3; ++c)
                    ratio.at(i, j, c) = std::min(keep1.at(i, j, c) / p.shaft_keep0.at(i, j, c), 1.0f / min_keep);
        // A 3 x 3 binomial over the sky nodes: the jittered segment that crosses a shadow's edge
        // makes each node's loss noisy by about a step's share.
        {
            ImageF smooth = ratio;
            for (int j = 0; j < gh; ++j)
                for (int i = 0; i < gw; ++i) {
                    const int cx = std::min(f.w - 1, i * k + k / 2), cy = std::min(f.h - 1, j * k + k / 2);
                    if (alpha.at(cx, cy, 0) <= 0.02f) continue;
                    float acc[3] = {0, 0, 0}, wsum = 0;
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int di = -1; di <= 1; ++di) {
                            const int ii = i + di, jj = j + dj;
                            if (ii < 0 || jj < 0 || ii >= gw || jj >= gh) continue;
                            const int qx = std::min(f.w - 1, ii * k + k / 2), qy = std::min(f.h - 1, jj * k + k / 2);
                            if (alpha.at(qx, qy, 0) <= 0.02f) continue;
                            const float wq = float((2 - std::abs(di)) * (2 - std::abs(dj)));
                            for (int c = 0; c < 3; ++c) acc[c] += wq * ratio.at(ii, jj, c);
                            wsum += wq;
                        }
                    for (int c = 0; c < 3; ++c) smooth.at(i, j, c) = acc[c] / wsum;
                }
            ratio = std::move(smooth);
        }
        imaging::ensure_size(f.buf.shaft, f.w, f.h, 3);
        parallel_tiles(Roi{0, 0, f.w, f.h}, f.ctx, [&](const Tile& t) {
            for (int y = t.roi.y0; y < t.roi.y1; ++y)
                for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                    float* o = f.buf.shaft.pixel(x, y);
                    const float a = alpha.at(x, y, 0);
                    if (a <= 0.02f) {
                        o[0] = o[1] = o[2] = 1.0f;
                        continue;
                    }
                    const float fx = (float(x) + 0.5f) / float(k) - 0.5f, fy = (float(y) + 0.5f) / float(k) - 0.5f;
                    const int i0 = std::clamp(int(std::floor(fx)), 0, gw - 1), j0 = std::clamp(int(std::floor(fy)), 0, gh - 1);
                    const int i1 = std::min(i0 + 1, gw - 1), j1 = std::min(j0 + 1, gh - 1);
                    const float tx = std::clamp(fx - float(i0), 0.0f, 1.0f), ty = std::clamp(fy - float(j0), 0.0f, 1.0f);
                    const int ni[4] = {i0, i1, i0, i1}, nj[4] = {j0, j0, j1, j1};
                    const float nw[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
                    float acc[3] = {0, 0, 0}, wsum = 0;
                    for (int q = 0; q < 4; ++q) {
                        const int cx = std::min(f.w - 1, ni[q] * k + k / 2), cy = std::min(f.h - 1, nj[q] * k + k / 2);
                        const float na = alpha.at(cx, cy, 0);
                        if (na <= 0.02f) continue;  // a foreground node holds no shaft
                        const float da = na - a;
                        const float wq = nw[q] / (1.0f + 100.0f * da * da) + 1e-6f;
                        const float* r = ratio.pixel(ni[q], nj[q]);
                        for (int c = 0; c < 3; ++c) acc[c] += wq * r[c];
                        wsum += wq;
                    }
                    for (int c = 0; c < 3; ++c) o[c] = wsum > 0.0f ? acc[c] / wsum : 1.0f;
                }
        });
        f.sky = std::make_unique<ShaftedSky>(std::move(f.sky), f.buf.shaft);
        f.shafts = true;
        if (f.keep_aovs()) f.publish("shafts", f.buf.shaft);
        return Status::ok();
    }
};

}  // namespace

const Pass& shafts() {
    static const ShaftsPass k;
    return k;
}

}  // namespace sunshift::render::passes
