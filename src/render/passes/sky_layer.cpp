// Pass sky_layer (paper 6.1, eq. 12, with one change): the relit sky C's, made a row at a time
// for the blend (a RowLayer). The paper's sky is P = t Cr + (1 - t) f(Cr), Cr rendered for the
// new sun. To keep the photo's own sky (its clouds, texture, camera colour) where the sun has
// not moved far, we blend with the photo's sky relit by the ratio of the transferred renders,
// Cs f(Cr1) / f(Cr0):
//     C's = (1 - t) Cs R + t P,   R = f1 / f0,
// so t = 0 (sun unmoved) returns the photo's sky exactly and t -> 1 the paper's. Cloud
// pixels keep the relit photo clouds whatever t (the cloud renderer replaces them later);
// with c the cloud cover around the pixel (the soft cloud mask blurred by 2 % of the frame
// height and normalised by the sky alpha's blur, at 1/4 size, plan.cpp cloud_cover):
//     C's = c Cs R + (1 - c) ((1 - t) Cs R + t (t Cr1 + (1 - t) f1))
//         = Cs R (1 - (1 - c) t) + (1 - c) t (t Cr1 + P),      P = (1 - t) f1.
// Near the photo's sun the "clouds" are mostly its halo: once the sun has moved their weight
// drops by the plan's halo part of the cover. The photo's sun and glare (the plan's glare
// layer G) are taken out of Cs once the sun has moved: Cs - m G; the glare pass draws them
// again around the new sun.
// With the volumetric clouds (clouds pass), k the pixel's soft cloud mask: keep relights
// the cloud part by the volume's ratio Rc in proportion to k,
//     Cs (c (R + k (Rc - R)) + (1 - c)(1 - t) R) + (1 - c) t (t Cr1 + P);
// remove, procedural and paper first replace Cs by the plan's clear sky E0 in proportion to
// k (Cs + k (E0 - Cs)) and keep no cloud (c = 0); paper then blends its transferred rendered
// cloud P_c in by k; add and procedural composite the rendered clouds over the result,
// L + T C's.
//   reads  rp (transfer), buf.sky_half and half_x/half_y (sky_render), t, moved; plan:
//          cloud_split, has_cloud_halo, glare, clear_fill; buf.cloud_colour, buf.cloud_over
//          (clouds); the photo
//   writes sky (a RowLayer), quarter_x/quarter_y (taps of the 1/4-size maps)
//   layers sky (through the blend), cloud_mask (the scene's)
#include <algorithm>
#include <memory>

#include <sunshift/core/color.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class SkyRows final : public RowLayer {
public:
    explicit SkyRows(const FrameState& f)
        : m_photo(*f.plan.photo), m_rp(f.rp), m_cr1(f.buf.sky_half), m_half_x(*f.half_x), m_half_y(*f.half_y),
          m_quarter_x(*f.quarter_x), m_quarter_y(*f.quarter_y), m_glare(f.plan.glare), m_f0(f.plan.f0), m_plan(f.plan) {
        m_cloud_map = f.plan.cloud_split.empty() ? nullptr : &f.plan.cloud_split;
        m_tf = float(f.t);
        m_mf = float(f.moved);
        m_halo_clear = m_cloud_map && f.plan.has_cloud_halo && f.moved > 0.0;
        m_sun_in_cloud = sun_in_cloud(f.plan);
        m_remove_glare = !m_glare.values.empty() && f.moved > 0.0;
        m_clip = f.plan.display_referred && f.moved > 0.0 && m_f0.gw == m_rp.gw && m_f0.gh == m_rp.gh;
        m_hw = m_cr1.width();
        m_qw = (f.w + RelightPlan::Data::kSmallFactor - 1) / RelightPlan::Data::kSmallFactor;
        const ImageF& mask = f.plan.scene->cloud_mask;
        m_mask = mask.empty() ? nullptr : &mask;
        const ImageF& sun_mask = f.plan.scene->sun_mask;
        m_sun = sun_mask.empty() ? nullptr : &sun_mask;
        m_keep = f.cloud_keep && m_mask;
        m_paper = f.cloud_paper && m_mask;
        m_fill = f.cloud_fill && m_mask;
        m_colour = (m_keep || m_paper) ? &f.buf.cloud_colour : nullptr;
        m_over = f.cloud_over ? &f.buf.cloud_over : nullptr;
        m_clear = m_fill ? &f.plan.clear_fill : nullptr;
        // The photo's clouds are not kept when they are taken out.
        m_kept_clouds = !m_fill;
    }

    const char* name() const override { return "sky"; }
    // gv: 6 gw floats (the grid interpolated vertically); hv: 3 x half width (the half-size
    // sky, likewise), then the cover's 2 x quarter width, then the clear fill's 3 x quarter width.
    // Then, for the clipped photo's bound, f0 (3 x gw, likewise).
    std::size_t scratch_floats() const override { return std::size_t(9 * m_rp.gw + 3 * m_hw + 5 * m_qw); }

    void row(int y, int x0, int x1, float* scratch, float* out) const override {
        float* gv = scratch;
        float* hv = scratch + 6 * m_rp.gw;
        prepare_row(y, gv, hv);
        // The per-pixel constants as locals (a float store may alias a float member).
        const float* f0v = hv + 3 * m_hw + 5 * m_qw;
        const Consts k{m_tf, m_mf, m_halo_clear, m_cloud_map != nullptr && m_kept_clouds, m_clip ? f0v : nullptr, double(y) + 0.5};
        const float* photo_row = m_photo.row(y);
        const bool volume = m_keep || m_paper || m_fill || m_over;
        if (!volume) {
            for (int x = x0; x < x1; ++x) {
                if (m_remove_glare && m_glare.contains(x, y)) {
                    float cs[3];
                    without_glare(k.mf, x, y, photo_row + 3 * x, cs);
                    pixel(k, x, gv, hv, cs, nullptr, out + 3 * x);
                } else {
                    pixel(k, x, gv, hv, photo_row + 3 * x, nullptr, out + 3 * x);
                }
            }
            return;
        }
        const float* mask_row = m_mask ? m_mask->row(y) : nullptr;
        const float* sun_row = m_sun ? m_sun->row(y) : nullptr;
        const float* fill_v = hv + 3 * m_hw + 2 * m_qw;
        for (int x = x0; x < x1; ++x) {
            float cs[3] = {photo_row[3 * x], photo_row[3 * x + 1], photo_row[3 * x + 2]};
            if (m_remove_glare && m_glare.contains(x, y)) without_glare(k.mf, x, y, photo_row + 3 * x, cs);
            const float m0 = mask_row ? mask_row[x] : 0.0f;
            const float sun = sun_row ? sun_row[x] : 0.0f;
            // The paper's clouds take a sun in cloud's disc as well (plan.h paper_share).
            const float m = m_paper ? paper_share(m_plan, m0, sun) : m0;
            if (m_fill && m > 0.0f) {
                // The photo's cloud replaced by its clear sky in proportion to the soft mask.
                const float* q0 = fill_v + 3 * m_quarter_x.i0[std::size_t(x)];
                const float* q1 = fill_v + 3 * m_quarter_x.i1[std::size_t(x)];
                const float qx = m_quarter_x.t[std::size_t(x)];
                for (int c = 0; c < 3; ++c) cs[c] += m * (q0[c] + qx * (q1[c] - q0[c]) - cs[c]);
            }
            const float* rc = m_keep && FrameState::keep_marches(m, sun) ? m_colour->pixel(x, y) : nullptr;
            float* o = out + 3 * x;
            pixel(k, x, gv, hv, cs, rc, o, m, sun);
            if (m_paper && m >= FrameState::kCloudMin) {
                const float* pc = m_colour->pixel(x, y);
                for (int c = 0; c < 3; ++c) o[c] += m * (pc[c] - o[c]);
            }
            if (m_over) {
                const float* ov = m_over->pixel(x, y);
                for (int c = 0; c < 3; ++c) o[c] = ov[c] + ov[3] * o[c];
            }
        }
    }

private:
    // Per row: the grid and the half-size sky interpolated vertically once, then each pixel
    // interpolates horizontally.
    void prepare_row(int y, float* gv, float* hv) const {
        const int j = y >> m_rp.shift;
        const float ty = float(y & (m_rp.step - 1)) / float(m_rp.step);
        const float* ga = m_rp.values.row(j);
        const float* gb = m_rp.values.row(j + 1);
        for (int i = 0; i < 6 * m_rp.gw; ++i) gv[i] = ga[i] + ty * (gb[i] - ga[i]);
        const float* c0 = m_cr1.row(m_half_y.i0[std::size_t(y)]);
        const float* c1 = m_cr1.row(m_half_y.i1[std::size_t(y)]);
        const float hy = m_half_y.t[std::size_t(y)];
        for (int i = 0; i < 3 * m_hw; ++i) hv[i] = c0[i] + hy * (c1[i] - c0[i]);
        if (m_cloud_map) {
            const float* q0 = m_cloud_map->row(m_quarter_y.i0[std::size_t(y)]);
            const float* q1 = m_cloud_map->row(m_quarter_y.i1[std::size_t(y)]);
            const float qy = m_quarter_y.t[std::size_t(y)];
            float* cv = hv + 3 * m_hw;
            for (int i = 0; i < 2 * m_qw; ++i) cv[i] = q0[i] + qy * (q1[i] - q0[i]);
        }
        if (m_clip) {
            const float* a = m_f0.values.row(j);
            const float* b = m_f0.values.row(j + 1);
            float* o = hv + 3 * m_hw + 5 * m_qw;
            for (int i = 0; i < 3 * m_rp.gw; ++i) o[i] = a[i] + ty * (b[i] - a[i]);
        }
        if (m_clear) {
            const float* q0 = m_clear->row(m_quarter_y.i0[std::size_t(y)]);
            const float* q1 = m_clear->row(m_quarter_y.i1[std::size_t(y)]);
            const float qy = m_quarter_y.t[std::size_t(y)];
            float* cv = hv + 3 * m_hw + 2 * m_qw;
            for (int i = 0; i < 3 * m_qw; ++i) cv[i] = q0[i] + qy * (q1[i] - q0[i]);
        }
    }

    // Cs - m G: the photo's glare taken out once the sun has moved.
    void without_glare(float mf, int x, int y, const float* ph, float cs[3]) const {
        const float* g = m_glare.values.pixel(x - m_glare.x0, y - m_glare.y0);
        for (int c = 0; c < 3; ++c) cs[c] = ph[c] - mf * g[c];
    }

    struct Consts {
        float tf, mf;
        bool halo_clear, cloud;
        const float* f0v;  // f0 interpolated along the row (3 x gw), or null: no clip bound
        double yc;         // the row's centre, pixels
    };

    // cs_px: the sky to relight (the photo, less its glare once the sun has moved). rc: the
    // volume's ratio for the photo's cloud at this pixel (clouds pass, keep), or null: the
    // cloud term takes the clear sky's ratio R as well.
    void pixel(const Consts& k, int x, const float* gv, const float* hv, const float* cs_px, const float* rc,
               float o[3], float m = 0.0f, float sun = 0.0f) const {
        const int i = x >> m_rp.shift;
        const float tx = float(x & (m_rp.step - 1)) / float(m_rp.step);
        const float* g0 = gv + 6 * i;
        const float* g1 = g0 + 6;
        const float* h0 = hv + 3 * m_half_x.i0[std::size_t(x)];
        const float* h1 = hv + 3 * m_half_x.i1[std::size_t(x)];
        const float hx = m_half_x.t[std::size_t(x)];
        float cloud = 0.0f;
        if (k.cloud) {
            const float* q0 = hv + 3 * m_hw + 2 * m_quarter_x.i0[std::size_t(x)];
            const float* q1 = hv + 3 * m_hw + 2 * m_quarter_x.i1[std::size_t(x)];
            const float qx = m_quarter_x.t[std::size_t(x)];
            cloud = q0[0] + qx * (q1[0] - q0[0]);
            if (k.halo_clear) cloud -= k.mf * (q0[1] + qx * (q1[1] - q0[1]));
        }
        // A sun the plan finds in cloud (has_cloud_halo false) is the cloud's glow: its disc
        // is all cloud (with the cover around it, 0.7 in a bright overcast, the rendered clear
        // sky took the rest and left a blue disc). Only where the photo's clouds are kept:
        // removed, they leave clear sky there as around it.
        if (m_sun_in_cloud && k.cloud) cloud = std::max(cloud, sun);
        const float mix = (1.0f - cloud) * k.tf, keep = 1.0f - mix;  // c + (1 - c)(1 - t) = 1 - (1 - c) t
        // The pixel's cloud share for the volume's ratio: the mask, or under the sun (where
        // the mask was cleared) the cover around it (all of it for a sun in cloud, above).
        if (rc) m = std::max(m, sun * cloud);
        // A clipped sky bounds f0 in R's denominator (plan.h clip_weight): the rendered
        // aureole at the photo's sun is above the white the photo recorded. On luminance, one
        // factor for the three channels: per channel, channels clipped at different levels
        // relit the glow in stripes of magenta and green.
        float clip = 1.0f;
        if (k.f0v) {
            const float v = std::max({cs_px[0], cs_px[1], cs_px[2]});
            if (v > 0.90f) {
                float f0[3];
                for (int c = 0; c < 3; ++c) f0[c] = k.f0v[3 * i + c] + tx * (k.f0v[3 * i + 3 + c] - k.f0v[3 * i + c]);
                const float l0 = luminance(f0), lv = luminance(cs_px);
                const float near = near_photo_sun(m_plan, x + 0.5, k.yc);
                const float den = l0 + k.mf * near * clip_weight(v) * (std::min(l0, lv) - l0);
                clip = (l0 + 1e-4f) / (den + 1e-4f);
            }
        }
        for (int c = 0; c < 3; ++c) {
            const float ratio = clip * (g0[c] + tx * (g1[c] - g0[c]));
            const float paper = g0[3 + c] + tx * (g1[3 + c] - g0[3 + c]);
            const float r1 = h0[c] + hx * (h1[c] - h0[c]);
            // Cs (c Rc + (1 - c)(1 - t) R): the cloud part relit by the volume's ratio, in
            // proportion m to the pixel's cloud (Rc = m Rvol + (1 - m) R).
            const float relit = rc ? cloud * (ratio + m * (rc[c] - ratio)) + (keep - cloud) * ratio : ratio * keep;
            o[c] = cs_px[c] * relit + mix * (k.tf * r1 + paper);
        }
    }

    const ImageF& m_photo;
    const CoarseGrid& m_rp;
    const ImageF& m_cr1;
    const imaging::ExpandTaps &m_half_x, &m_half_y, &m_quarter_x, &m_quarter_y;
    const MapCrop& m_glare;
    const CoarseGrid& m_f0;
    const RelightPlan::Data& m_plan;
    const ImageF* m_cloud_map = nullptr;
    const ImageF *m_mask = nullptr, *m_sun = nullptr, *m_colour = nullptr, *m_over = nullptr, *m_clear = nullptr;
    float m_tf = 0, m_mf = 0;
    bool m_halo_clear = false, m_sun_in_cloud = false, m_remove_glare = false, m_clip = false;
    bool m_keep = false, m_paper = false, m_fill = false, m_kept_clouds = true;
    int m_hw = 0, m_qw = 0;
};

class SkyLayerPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Sky layer",
                                "6.1 (eq. 12, the photo's sky relit by f1 / f0)",
                                {{"photo", Varies::photo},
                                 {"plan.cloud_split", Varies::photo},
                                 {"plan.glare", Varies::photo},
                                 {"plan.clear_fill", Varies::photo},
                                 {"rp", Varies::sun},
                                 {"buf.cloud_colour", Varies::sun},
                                 {"buf.cloud_over", Varies::sun},
                                 {"buf.sky_half", Varies::sun},
                                 {"t", Varies::sun},
                                 {"moved", Varies::sun}},
                                {"sky", "quarter_x", "quarter_y"},
                                {"sky", "cloud_mask"}};
        return k;
    }

    Status run(FrameState& f) const override {
        constexpr int kSmall = RelightPlan::Data::kSmallFactor;
        const int qw = (f.w + kSmall - 1) / kSmall, qh = (f.h + kSmall - 1) / kSmall;
        f.quarter_x.emplace(f.w, qw, kSmall);
        f.quarter_y.emplace(f.h, qh, kSmall);
        f.sky = std::make_unique<SkyRows>(f);
        if (f.keep_aovs()) f.publish("cloud_mask", f.plan.scene->cloud_mask);
        return Status::ok();
    }
};

}  // namespace

const Pass& sky_layer() {
    static const SkyLayerPass k;
    return k;
}

}  // namespace sunshift::render::passes
