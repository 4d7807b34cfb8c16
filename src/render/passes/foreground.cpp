// Pass foreground (paper 6.2, eqs. 13 and 14): the foreground recoloured for the new sun, made
// a row at a time for the blend (a RowLayer).
//
// Gain. The paper keeps Q = mean(Cf) / mean(Cs): mean(C'f) = Q mean(C's), C'f = Cf mean(C'f)
// / mean(Cf) (eq. 13), a per-channel gain mean(C's) / mean(Cs). We replace its luminance by
// the ratio of the foreground's illuminance, sun + sky (new / original; plan.cpp
// ground_irradiance, on surfaces spread over the upper hemisphere by default), which falls
// monotonically as the sun sets, keeping eq. 13's colour (settings.foreground.gain "sky");
// by default ("irradiance") the colour comes from the irradiance ratio per channel as well:
// eq. 13's colour follows the VISIBLE sky, which turns white toward the sun and blue away
// from it, so a sideways move of the sun recoloured the ground by up to 6 % on the shared
// photos.
//
// Hunt effect (eq. 14): C''f = (C'f / L'f)^s L'f with s = (illuminance on the foreground,
// new / original, at most 1)^(1/4), the illuminance being the visible sun's AND the sky's
// (hunt_light "total", the default: a hidden sun leaves the skylight, and the Hunt effect
// follows the adapting luminance), or the paper's "normalised cosine-weighted power of the
// visible sun" ("sun": visible fraction ratio x direct illuminance ratio^(1/4), which greys
// the scene completely whenever the sun is hidden). The 4th root because the plain ratio
// already greys a golden-hour scene (sun at 10 degrees: ratio 0.2), which real golden hours
// are not.
//
// Under the foreground's soft edge the photo holds sky colours; a frame that changes the
// foreground's light a lot relights the foreground's own colours there instead (the plan's
// push-pull fill), by beta = |log2 of the luminance gain| / 2 in [0, 1] (fully from a 4x
// change on): an unmoved sun (gain 1) relights the photo itself. With aerial perspective the
// photo's haze H = min(S0, 0.8 P) (the in-scatter at the original sun, at most 80 % of the
// pixel: depth and the model's clear air are estimates) comes off the surface, which is
// relit; H S1 / S0 (the same haze under the new sun) goes back after the Hunt effect.
// Before all of this, once the sun has moved (m > 0), the photo's glare veil comes off the
// foreground: photo - m V, V the plan's glare_foreground (the sky's halo profile over the
// ground, at most 70 % of a pixel), and its lens-flare ghosts: - m F, F the plan's
// flare_ghosts (analysis/flare_ghosts.cpp); the glare pass draws the glare again at the new
// sun, the flare pass (--flare) the new sun's ghosts.
// With shadows (shadows.cpp) each pixel's gain is the global one times its own sun and sky
// light against the global model's: only the direct sun follows the pixel's visibility.
//   reads  plan: irradiance0, vis0, sun_power0, foreground_fill, aerial0, glare_foreground, flare_ghosts,
//          visibility0; buf.visibility (shadows);
//          moved (sun_placement); the photo, sky alpha,
//          depth; sun1, vis1, vis_ratio (sun_placement); aerial1 (aerial); the sky rows
//          (sky_layer, for gain "sky"); settings.foreground
//   writes gain, hunt_s, beta, foreground (a RowLayer)
//   layers foreground (through the blend)
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <sunshift/core/color.h>
#include <sunshift/core/fast_math.h>
#include <sunshift/core/parallel.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"
#include "render/plan/lighting.h"

namespace sunshift::render::passes {
namespace {

// Hunt effect (eq. 14) on one colour plane of a row: C'' = (C' / L')^s L' where L' > 0.
// Branch-free with restrict pointers, one power per iteration, so it vectorises (GCC 12
// gives up on if-converting three powers in one loop body).
void hunt_plane(float* __restrict c, const float* __restrict lum, int n, float s) {
    for (int x = 0; x < n; ++x) {
        const float l = lum[x];
        const bool lit = l > 0.0f;
        const float v = fast_pow(std::max(c[x] / (lit ? l : 1.0f), 0.0f), s) * l;
        c[x] = lit ? v : c[x];
    }
}

class ForegroundRows final : public RowLayer {
public:
    explicit ForegroundRows(const FrameState& f)
        : m_photo(*f.plan.photo), m_alpha(f.plan.scene->sky_alpha), m_fill(f.plan.foreground_fill),
          m_quarter_x(*f.quarter_x), m_quarter_y(*f.quarter_y), m_plan(f.plan), m_aerial1(f.aerial1) {
        for (int c = 0; c < 3; ++c) m_g[c] = float(f.gain[std::size_t(c)]);
        m_hs = float(f.hunt_s);
        m_hunt = f.hunt_s < 1.0;
        m_beta = f.beta;
        m_aerial = f.plan.aerial_perspective;
        m_moved = float(f.moved);
        m_shadow = f.shadows && !f.plan.visibility0.empty();
        if (m_shadow) {
            m_v0 = &f.plan.visibility0;
            m_v1 = &f.buf.visibility;
            glm::dvec3 d0, k0, d1, k1;
            surface_light(f.plan, f.plan.sun0, d0, k0);
            surface_light(f.plan, f.sun1, d1, k1);
            for (int c = 0; c < 3; ++c) {
                m_d0[c] = float(d0[c]);
                m_k0[c] = float(k0[c]);
                m_d1[c] = float(d1[c]);
                m_k1[c] = float(k1[c]);
                // The global gain's model: every pixel lit by the visible fraction of the disc.
                const double den = d0[c] * f.plan.vis0 + k0[c], num = d1[c] * f.vis1 + k1[c];
                m_inv_global[c] = num > 0 && den > 0 ? float(den / num) : 1.0f;
            }
            m_max_k = float(f.settings.lighting.shadow.max_gain);
        }
    }

    const char* name() const override { return "foreground"; }
    // planes (r, g, b, luminance: 4 n), the aerial haze (3 n), the edge-filled photo (3 n).
    // ... and the per-pixel gains with shadows (3 n).
    std::size_t scratch_floats() const override { return std::size_t(13 * m_photo.width()); }

    void row(int y, int x0, int x1, float* scratch, float* out) const override {
        // Locals, not members, in the loops: a store through a float* may alias a float
        // member, which would then be reloaded every iteration and the loop not vectorised.
        const float g[3] = {m_g[0], m_g[1], m_g[2]};
        const float beta = m_beta, hs = m_hs;
        const int n = x1 - x0;
        float* pr = scratch;
        float* pg = pr + n;
        float* pbl = pg + n;
        float* pl = pbl + n;
        float* haze = pl + n;
        float* mixed = haze + 3 * n;
        float* gpx = mixed + 3 * n;
        const float* ph = m_photo.row(y) + 3 * x0;  // indexed by x - x0
        // The photo's glare veil and its lens-flare ghosts come off once the sun has moved
        // (plan glare_foreground, flare_ghosts).
        for (const MapCrop* layer : {&m_plan.glare_foreground, &m_plan.flare_ghosts}) {
            const MapCrop& veil = *layer;
            if (m_moved <= 0.0f || veil.values.empty() || y < veil.y0 || y >= veil.y0 + veil.values.height())
                continue;
            const float m = m_moved;
            for (int x = x0; x < x1; ++x) {
                const int i = x - x0;
                float* o = mixed + 3 * i;
                if (veil.contains(x, y)) {
                    const float* v = veil.values.pixel(x - veil.x0, y - veil.y0);
                    for (int c = 0; c < 3; ++c) o[c] = std::max(0.0f, ph[3 * i + c] - m * v[c]);
                } else if (o != ph + 3 * i) {
                    for (int c = 0; c < 3; ++c) o[c] = ph[3 * i + c];
                }
            }
            ph = mixed;
        }
        if (beta > 0.0f) {
            const float* fill0 = m_fill.row(m_quarter_y.i0[std::size_t(y)]);
            const float* fill1 = m_fill.row(m_quarter_y.i1[std::size_t(y)]);
            const float ty = m_quarter_y.t[std::size_t(y)];
            const float* a = m_alpha.row(y);
            for (int x = x0; x < x1; ++x) {
                const int i = x - x0;
                const float k = beta * foreground_hole(a[x]);
                float* o = mixed + 3 * i;
                if (k <= 0.0f) {
                    for (int c = 0; c < 3; ++c) o[c] = ph[3 * i + c];
                    continue;
                }
                const int i0 = 3 * m_quarter_x.i0[std::size_t(x)], i1 = 3 * m_quarter_x.i1[std::size_t(x)];
                const float* a0 = fill0 + i0;
                const float* a1 = fill0 + i1;
                const float* b0 = fill1 + i0;
                const float* b1 = fill1 + i1;
                const float tx = m_quarter_x.t[std::size_t(x)];
                for (int c = 0; c < 3; ++c) {
                    const float top = a0[c] + tx * (a1[c] - a0[c]), bot = b0[c] + tx * (b1[c] - b0[c]);
                    o[c] = ph[3 * i + c] + k * (top + ty * (bot - top) - ph[3 * i + c]);
                }
            }
            ph = mixed;
        }
        // Shadows: each pixel's gain is the global one times its own sun and sky light against
        // the global model's (shadows.cpp): k = ((D1 V1 + K1) / (D0 V0 + K0)) / ((D1 v1 + K1) /
        // (D0 v0 + K0)), v the disc's visible fractions, in [0, max_gain].
        if (m_shadow) {
            const float* v0 = m_v0->row(y) + x0;
            const float* v1 = m_v1->row(y) + x0;
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < 3; ++c)
                    gpx[3 * i + c] = g[c] * shadow_gain_factor(m_d0[c], m_k0[c], m_d1[c], m_k1[c], v0[i], v1[i],
                                                               m_inv_global[c], m_max_k);
        }
        // Foreground in planes (r, g, b rows) so the Hunt powers vectorise.
        if (m_aerial) {
            const float* dep = m_plan.scene->depth.row(y);
            for (int x = x0; x < x1; ++x) {
                const int i = x - x0;
                float h0[3], h1[3];
                m_plan.aerial0.sample(x, y, dep[x], h0);
                m_aerial1.sample(x, y, dep[x], h1);
                const float* q = ph + 3 * i;
                float* plane[3] = {pr, pg, pbl};
                for (int c = 0; c < 3; ++c) {
                    const float hz = std::min(h0[c], 0.8f * std::max(q[c], 0.0f));
                    plane[c][i] = (q[c] - hz) * (m_shadow ? gpx[3 * i + c] : g[c]);
                    haze[std::size_t(3 * i + c)] = h0[c] > 1e-12f ? hz * (h1[c] / h0[c]) : 0.0f;
                }
            }
        } else if (m_shadow) {
            for (int i = 0; i < n; ++i) {
                pr[i] = ph[3 * i] * gpx[3 * i];
                pg[i] = ph[3 * i + 1] * gpx[3 * i + 1];
                pbl[i] = ph[3 * i + 2] * gpx[3 * i + 2];
            }
        } else {
            for (int i = 0; i < n; ++i) {
                pr[i] = ph[3 * i] * g[0];
                pg[i] = ph[3 * i + 1] * g[1];
                pbl[i] = ph[3 * i + 2] * g[2];
            }
        }
        if (m_hunt) {
            for (int i = 0; i < n; ++i) pl[i] = float(kLumR) * pr[i] + float(kLumG) * pg[i] + float(kLumB) * pbl[i];
            for (float* plane : {pr, pg, pbl}) hunt_plane(plane, pl, n, hs);
        }
        float* fg = out + 3 * x0;
        for (int i = 0; i < n; ++i) {
            fg[3 * i] = pr[i];
            fg[3 * i + 1] = pg[i];
            fg[3 * i + 2] = pbl[i];
        }
        if (m_aerial)
            for (int i = 0; i < 3 * n; ++i) fg[i] += haze[i];
    }

private:
    const ImageF &m_photo, &m_alpha, &m_fill;
    const imaging::ExpandTaps &m_quarter_x, &m_quarter_y;
    const RelightPlan::Data& m_plan;
    const AerialGrid& m_aerial1;
    float m_g[3] = {1, 1, 1}, m_hs = 1, m_beta = 0, m_moved = 0;
    bool m_hunt = false, m_aerial = false, m_shadow = false;
    const ImageF *m_v0 = nullptr, *m_v1 = nullptr;
    float m_d0[3] = {}, m_k0[3] = {}, m_d1[3] = {}, m_k1[3] = {}, m_inv_global[3] = {1, 1, 1}, m_max_k = 1;
};

class ForegroundPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Foreground recolour + Hunt",
                                "6.2 (eqs. 13 and 14)",
                                {{"photo", Varies::photo},
                                 {"plan.irradiance0", Varies::photo},
                                 {"plan.foreground_fill", Varies::photo},
                                 {"plan.glare_foreground", Varies::photo},
                                 {"plan.flare_ghosts", Varies::photo},
                                 {"sun1", Varies::sun},
                                 {"moved", Varies::sun},
                                 {"vis1", Varies::sun},
                                 {"aerial1", Varies::sun},
                                 {"plan.visibility0", Varies::photo},
                                 {"buf.visibility", Varies::sun},
                                 {"sky", Varies::sun},
                                 {"settings.foreground", Varies::settings}},
                                {"gain", "hunt_s", "beta", "foreground"},
                                {"foreground"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        const ForegroundSettings& s = f.settings.foreground;
        // Foreground gain (eq. 13, replaced in luminance, see the file comment).
        std::array<double, 3> gain{1.0, 1.0, 1.0};
        const glm::dvec3 e0 = p.irradiance0, e1 = ground_irradiance(p, f.sun1, f.vis1);
        const double y_ratio = luminance_of(e0) > 0 ? luminance_of(e1) / luminance_of(e0) : 1.0;
        if (s.gain == "irradiance") {
            // Colour from the irradiance too: independent of where the camera looks.
            for (int c = 0; c < 3; ++c) gain[std::size_t(c)] = e0[c] > 0 ? e1[c] / e0[c] : y_ratio;
        } else {
            // Eq. 13's colour: mean new sky / mean photo sky (the disc left out: it would
            // dominate the mean); a sky-less photo takes the renders' means.
            std::array<double, 4> m0{}, m1{};
            if (p.has_sky) {
                const ImageF& alpha = p.scene->sky_alpha;
                const RowLayer& sky = *f.sky;
                m0 = p.photo_sky;
                m1 = deterministic_reduce(
                    p.photo->roi(), f.ctx, std::array<double, 4>{},
                    [&](const Roi& r) {
                        std::array<double, 4> q{};
                        std::vector<float> scratch(sky.scratch_floats()), row(std::size_t(3 * f.w));
                        for (int y = r.y0; y < r.y1; ++y) {
                            sky.row(y, r.x0, r.x1, scratch.data(), row.data());
                            for (int x = r.x0; x < r.x1; ++x) {
                                const double a = alpha.at(x, y, 0);
                                if (a <= 0.0) continue;
                                for (int c = 0; c < 3; ++c) q[std::size_t(c)] += a * row[std::size_t(3 * x + c)];
                            }
                        }
                        return q;
                    },
                    [](std::array<double, 4> a, const std::array<double, 4>& b) {
                        for (std::size_t i = 0; i < 4; ++i) a[i] += b[i];
                        return a;
                    });
            } else {
                m0 = weighted_mean_rgb(p.cr0, ImageF(), f.ctx);
                m1 = weighted_mean_rgb(f.buf.sky_small, ImageF(), f.ctx);
            }
            for (int c = 0; c < 3; ++c)
                gain[std::size_t(c)] = m0[std::size_t(c)] > 0 ? m1[std::size_t(c)] / m0[std::size_t(c)] : 1.0;
            const double gy = 0.2126 * gain[0] + 0.7152 * gain[1] + 0.0722 * gain[2];
            for (double& g : gain) g = gy > 0 ? g / gy * y_ratio : y_ratio;
        }
        f.gain = gain;

        // Hunt's s.
        double hs = 1.0;
        if (s.hunt && s.hunt_light == "sun") {
            // The paper's s: (visibility ratio) x (direct illuminance ratio)^(1/4): an occluded
            // or set sun greys the scene; a low but visible one (golden hour) only a little.
            const double p1 = f.vis1 * direct_illuminance(p, f.sun1);
            const double e_ratio =
                p.sun_power0 > 0 ? std::clamp((p1 / std::max(f.vis1, 1e-12)) / (p.sun_power0 / p.vis0), 0.0, 1.0) : 1.0;
            hs = f.vis1 > 0 ? f.vis_ratio * std::pow(e_ratio, 0.25) : 0.0;
        } else if (s.hunt) {
            // The eye adapts to all the light (Hunt 1952: colourfulness falls with the adapting
            // luminance), sun and sky: s = (E1 / E0)^(1/4) at most 1, E the foreground's
            // illuminance (visible direct + sky) for the new and the original sun. A sun behind a
            // cloud or a ridge leaves the skylight (s ~ 0.6-0.7 at noon), twilight greys the
            // scene gradually (s ~ 0.2-0.3 with the sun at -5 degrees), and never to grey.
            const double l0 = luminance_of(p.irradiance0), l1 = luminance_of(ground_irradiance(p, f.sun1, f.vis1));
            hs = l0 > 0 ? std::pow(std::clamp(l1 / l0, 0.0, 1.0), 0.25) : 1.0;
        }
        f.hunt_s = hs;
        f.frame.hunt_s = hs;

        const double gy = kLumR * gain[0] + kLumG * gain[1] + kLumB * gain[2];
        f.beta = p.foreground_fill.empty() || !(gy > 0) ? 0.0f
                                                        : float(std::clamp(std::fabs(std::log2(gy)) / 2.0, 0.0, 1.0));
        f.frame.edge_fill = f.beta;
        f.foreground = std::make_unique<ForegroundRows>(f);
        return Status::ok();
    }
};

}  // namespace

const Pass& foreground() {
    static const ForegroundPass k;
    return k;
}

}  // namespace sunshift::render::passes
