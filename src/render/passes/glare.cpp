// Pass glare (beyond the paper; its lens flare comes here later): the photo's glare drawn
// around the moved sun as a screen layer on the displayed frame, o = 1 - (1 - o)(1 - g).
// Glare is the camera's (bloom, veiling), not the scene's, so it is not in frame.hdr.
//
// g = scale x profile(d / stretch), the plan's radial glare profile (luminance) in the new
// disc's colour (its radiance over its luminance: the photo's halo also holds the colour of
// what it lit, and golden cloud rims drew a red disc around a noon sun), x the visible
// fraction ratio and the move m. Size: the lens spreads the disc's light as L PSF(d), and a
// power-law PSF ~ d^-4 (a lens's halo falls off steeply) puts any given level, the clip
// included, at a radius ~ L^(1/4): the profile is stretched by that (within [0.6, 1]) rather
// than dimmed, so a clipped sun stays white at its core. Only the core is drawn, as a soft
// blob (a smooth fall from 0.4 to 1.8 sun radii, the profile squared): the whole profile,
// flat-topped out to 8 radii, read as a huge white disc; the wide aureole is the rendered
// sky's own. Over the foreground at a tenth of its strength: veiling glare does cover it, but
// a full-strength disc over a dark ground read as a stain (and false suns made one).
//   reads  frame.image (tone_map); plan: glare, glare_profile, sun radiance at the original
//          disc; sun1, moved, vis_ratio; scene sky_alpha; settings.glare
//   writes frame.image
#include <algorithm>
#include <cmath>
#include <vector>

#include <sunshift/core/color.h>

#include "imaging/filters.h"
#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class GlarePass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Glare",
                                "beyond the paper: the photo's glare carried to the new sun",
                                {{"plan.glare_profile", Varies::photo},
                                 {"scene.sky_alpha", Varies::photo},
                                 {"sun1", Varies::sun},
                                 {"vis_ratio", Varies::sun},
                                 {"frame.image", Varies::sun},
                                 {"settings.glare", Varies::settings}},
                                {"frame.image"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        if (!f.settings.glare.enabled || p.glare.values.empty() || !(f.moved > 0.0)) return Status::ok();
        // The photo's glare at the new sun: an integer shift of its layer and a per-channel scale.
        double px1 = 0, py1 = 0;
        const glm::dvec3 l0 = p.sun_disc_radiance0, l1 = p.sky->sun_radiance(p.camera_pos, f.sun1, f.sun1, 1.0);
        if (!p.camera.project(f.sun1, px1, py1) || !(luminance_of(l0) > 0)) return Status::ok();
        const int gcx = int(std::lround(px1 - 0.5)), gcy = int(std::lround(py1 - 0.5));
        const double raw = luminance_of(l1) / luminance_of(l0);
        float gscale[3];
        for (int c = 0; c < 3; ++c) {
            const double colour = luminance_of(l1) > 0 ? l1[c] / luminance_of(l1) : 0.0;
            gscale[c] = float(f.moved * f.vis_ratio * colour);
        }
        const float gstretch = float(std::clamp(std::pow(std::max(raw, 1e-9), 1.0 / 4.0), 0.6, 1.0));
        if (!(gscale[0] > 0 || gscale[1] > 0 || gscale[2] > 0)) return Status::ok();

        const int gbins = int(p.glare_profile.size() / 3),
                  gr = int(std::min(gstretch * p.glare_radius_px, 1.8 * gstretch * p.sun_radius_px)) + 1;
        const float g_in = float(0.4 * gstretch * p.sun_radius_px), g_out = float(1.8 * gstretch * p.sun_radius_px);
        std::vector<float> glare_lum(static_cast<std::size_t>(gbins));
        for (int i = 0; i < gbins; ++i) glare_lum[std::size_t(i)] = luminance(&p.glare_profile[std::size_t(i) * 3]);
        const float inv_bin = float(1.0 / (gstretch * p.glare_bin_px));
        const ImageF& alpha = p.scene->sky_alpha;
        ImageF& image = f.frame.image;
        const int y0 = std::max(0, gcy - gr), y1 = std::min(f.h, gcy + gr);
        const int x0 = std::max(0, gcx - gr), x1 = std::min(f.w, gcx + gr);
        if (y1 > y0 && x1 > x0)
            imaging::parallel_ranges(y1 - y0, f.ctx, [&](int ya, int yb) {
                for (int y = y0 + ya; y < y0 + yb; ++y) {
                    float* pi = image.row(y);
                    for (int x = x0; x < x1; ++x) {
                        const float dd = std::sqrt(float((x - gcx) * (x - gcx) + (y - gcy) * (y - gcy)));
                        const int bin = int(dd * inv_bin);
                        if (bin >= gbins) continue;
                        const float a = alpha.at(x, y, 0);
                        const float wgt = a + 0.1f * (1.0f - a);
                        const float u = std::clamp((g_out - dd) / (g_out - g_in), 0.0f, 1.0f);
                        const float gp = glare_lum[std::size_t(bin)];
                        const float gl = gp * gp * u * u * (3.0f - 2.0f * u);
                        for (int c = 0; c < 3; ++c) {
                            const float g = std::min(1.0f, wgt * gscale[c] * gl);
                            float& o = pi[3 * x + c];
                            o = 1.0f - (1.0f - std::min(o, 1.0f)) * (1.0f - g);
                        }
                    }
                }
            });
        return Status::ok();
    }
};

}  // namespace

const Pass& glare() {
    static const GlarePass k;
    return k;
}

}  // namespace sunshift::render::passes
