// Pass composite (paper 6.3: the HDR result): the blended frame decompressed (x = c / (1 - c)),
// the new sun's disc added behind the foreground by the sky alpha (after the blend: its
// radiance is 10^5-10^6 times the sky's and the pyramid's band-limited weights would ring
// around it) and only once the sun has moved (an unmoved sun is the photo's own), then the
// exposure 2^EV. Fused with the tone map's statistics, gathered on every other pixel each way
// in the same pass: they need the exposed values, and a separate pass would read the whole
// frame again (13 MB at 1210 x 907) for a quarter of its pixels.
//   reads  frame.hdr (blend), sun_disc, moved; scene sky_alpha; settings.tone_map
//   writes frame.hdr (linear HDR, final), frame.image (its copy, >= 0, for the tone map),
//          tone_stats
#include <algorithm>
#include <cmath>

#include <sunshift/core/color.h>
#include <sunshift/core/fast_math.h>
#include <sunshift/core/parallel.h>

#include "imaging/pyramid.h"
#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class CompositePass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Composite (disc, exposure)",
                                "6.3 (the HDR result) and 5.1 (the disc)",
                                {{"frame.hdr", Varies::sun},
                                 {"sun_disc", Varies::sun},
                                 {"scene.sky_alpha", Varies::photo},
                                 {"settings.tone_map.exposure_ev", Varies::settings}},
                                {"frame.hdr", "frame.image", "tone_stats"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        Frame& frame = f.frame;
        imaging::ensure_size(frame.image, f.w, f.h, 3);
        const float expo = float(std::exp2(f.settings.tone_map.exposure_ev));
        const ImageF& alpha = f.plan.scene->sky_alpha;
        const bool need_stats = f.settings.tone_map.op != "none";
        const MapCrop& sun_disc = f.sun_disc;
        const double moved = f.moved;
        f.tone_stats = deterministic_reduce(
            frame.hdr.roi(), f.ctx, ToneStats{},
            [&](const Roi& r) {
                ToneStats q;
                for (int y = r.y0; y < r.y1; ++y) {
                    float* ph = frame.hdr.row(y);
                    float* pi = frame.image.row(y);
                    const bool sample_row = (y & 1) == 0;  // pixels with even x and y
                    for (int x = r.x0; x < r.x1; ++x) {
                        float* o = ph + 3 * x;
                        for (int c = 0; c < 3; ++c) {
                            const float v = std::clamp(o[c], 0.0f, 0.999999f);
                            o[c] = v / (1.0f - v);
                        }
                        bool on_disc = false;
                        if (sun_disc.contains(x, y)) {
                            const float* sp = sun_disc.values.pixel(x - sun_disc.x0, y - sun_disc.y0);
                            on_disc = sp[0] > 0.0f || sp[1] > 0.0f || sp[2] > 0.0f;
                            const float a = alpha.at(x, y, 0) * float(moved);
                            for (int c = 0; c < 3; ++c) o[c] += a * sp[c];
                        }
                        for (int c = 0; c < 3; ++c) {
                            o[c] *= expo;
                            pi[3 * x + c] = std::max(o[c], 0.0f);
                        }
                        if (!need_stats || !sample_row || (x & 1) != 0) continue;
                        const float l = luminance(pi + 3 * x);
                        q.log_sum += fast_log2(1e-4f + l);
                        q.samples += 1;
                        if (on_disc) continue;
                        // log10 = log2 x log10(2)
                        const float l10 = fast_log2(std::max(l, 1e-4f)) * 0.30103f;
                        const int bin = std::clamp(int((l10 + 4.0f) / 8.0f * (ToneStats::kBins - 1)), 0, ToneStats::kBins - 1);
                        q.hist[std::size_t(bin)] += 1;
                        q.n += 1;
                    }
                }
                return q;
            },
            [](ToneStats a, const ToneStats& q) {
                for (std::size_t i = 0; i < a.hist.size(); ++i) a.hist[i] += q.hist[i];
                a.n += q.n;
                a.log_sum += q.log_sum;
                a.samples += q.samples;
                return a;
            });
        return Status::ok();
    }
};

}  // namespace

const Pass& composite() {
    static const CompositePass k;
    return k;
}

}  // namespace sunshift::render::passes
