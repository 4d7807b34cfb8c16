// Pass tone_map (paper 6.3): Reinhard et al. 2002's photographic operator (post/tonemap.h),
// global or local, on the composite's frame.image. Key scale k = (log-average of the photo /
// of the frame)^adaptation (a camera partly re-exposing; 1 is Reinhard's own normalisation),
// white point max(1, k x the 99.9th percentile of luminance off the sun disc): white 1 and
// k 1 are the identity on [0, 1], so an unmoved sun gives back the input. "none" clamps to 1.
//   reads  frame.image, tone_stats (composite); plan: log_photo, log_samples;
//          settings.tone_map
//   writes frame.image (display-referred linear, [0, 1]), frame.key_scale
#include <algorithm>
#include <cmath>

#include <sunshift/post/tonemap.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class ToneMapPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Tone map",
                                "6.3 (photographic tone mapping, Reinhard et al. 2002)",
                                {{"plan.log_photo", Varies::photo},
                                 {"frame.image", Varies::sun},
                                 {"tone_stats", Varies::sun},
                                 {"settings.tone_map", Varies::settings}},
                                {"frame.image", "frame.key_scale"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        const ToneMapSettings& s = f.settings.tone_map;
        Frame& frame = f.frame;
        if (s.op == "none") {
            for (float& v : frame.image.data()) v = std::min(v, 1.0f);
            return Status::ok();
        }
        const ToneStats& stats = f.tone_stats;
        // White point: the 99.9th percentile of luminance off the disc, at least 1.
        double cum = 0.0, white = 1.0;
        for (int bin = 0; bin < ToneStats::kBins; ++bin) {
            cum += stats.hist[std::size_t(bin)];
            if (cum >= 0.999 * stats.n) {
                white = std::pow(10.0, (bin + 1) / double(ToneStats::kBins - 1) * 8.0 - 4.0);
                break;
            }
        }
        // Camera adaptation: a camera re-exposes a brighter or darker scene partly. The key
        // scale k = (Lavg_photo / Lavg_frame)^adaptation (log-averages; 0 = none, 1 =
        // Reinhard's full normalisation). An unmoved sun has k = 1.
        const double log_avg_ratio = (f.plan.log_photo - stats.log_sum) / std::max(1.0, stats.samples);
        const double k = std::pow(std::exp2(log_avg_ratio), s.adaptation);  // (log2 sums)
        frame.key_scale = k;
        white = std::max(1.0, white * k);
        if (s.op == "reinhard-local") post::tonemap_reinhard_local(frame.image, k, white, f.ctx);
        else post::tonemap_reinhard(frame.image, k, white, f.ctx);
        return Status::ok();
    }
};

}  // namespace

const Pass& tone_map() {
    static const ToneMapPass k;
    return k;
}

}  // namespace sunshift::render::passes
