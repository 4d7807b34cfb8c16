// Pass monochrome: a black-and-white photo (every pixel R = G = B, the plan's grayscale) stays
// black and white: the frame's Rec.709 luminance in every channel, HDR and display frames
// alike. The atmosphere's colour has nothing to land on in a monochrome picture.
//   reads  plan: grayscale; frame.image, frame.hdr
//   writes frame.image, frame.hdr
#include "imaging/filters.h"
#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

class MonochromePass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Monochrome",
                                "beyond the paper: grey-scale photos",
                                {{"plan.grayscale", Varies::photo}, {"frame.image", Varies::sun}, {"frame.hdr", Varies::sun}},
                                {"frame.image", "frame.hdr"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        if (!f.plan.grayscale) return Status::ok();
        for (ImageF* im : {&f.frame.image, &f.frame.hdr})
            imaging::parallel_ranges(f.h, f.ctx, [&](int ya, int yb) {
                for (int y = ya; y < yb; ++y) {
                    float* o = im->row(y);
                    for (int x = 0; x < f.w; ++x, o += 3) {
                        const float lum = 0.2126f * o[0] + 0.7152f * o[1] + 0.0722f * o[2];
                        o[0] = o[1] = o[2] = lum;
                    }
                }
            });
        return Status::ok();
    }
};

}  // namespace

const Pass& monochrome() {
    static const MonochromePass k;
    return k;
}

}  // namespace sunshift::render::passes
