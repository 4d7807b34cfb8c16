// Exposure metering and scaling (Reinhard, Stark, Shirley & Ferwerda 2002, section 3).
#include <sunshift/post/exposure.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

namespace sunshift::post {

Status validate(const ExposureSettings& s) {
    if (!(s.exposure_ev >= -30.0 && s.exposure_ev <= 30.0))
        return Status::invalid_argument("exposure must be in [-30, 30] EV, got " +
                                        std::to_string(s.exposure_ev));
    if (!(s.key > 0.0 && s.key <= 1.0))
        return Status::invalid_argument("exposure key must be in (0, 1], got " +
                                        std::to_string(s.key));
    return Status::ok();
}

double log_average_luminance(const ImageF& img, const ExecContext& ctx, bool skip_black) {
    if (img.empty() || img.channels() < 3) return 0.0;
    // delta keeps log() finite on black pixels (Reinhard's eq. 1).
    constexpr double kDelta = 1e-6;
    struct Sum {
        double log_sum = 0.0;
        std::int64_t n = 0;
    };
    const Sum sum = deterministic_reduce(
        img.roi(), ctx, Sum{},
        [&](const Roi& r) {
            Sum s;
            for (int y = r.y0; y < r.y1; ++y) {
                const float* p = img.pixel(r.x0, y);
                for (int x = r.x0; x < r.x1; ++x, p += img.channels()) {
                    const double lum = std::max(0.0, kLumR * p[0] + kLumG * p[1] + kLumB * p[2]);
                    if (skip_black && lum == 0.0) continue;
                    s.log_sum += std::log(kDelta + lum);
                    ++s.n;
                }
            }
            return s;
        },
        [](Sum a, const Sum& b) { return Sum{a.log_sum + b.log_sum, a.n + b.n}; });
    return sum.n > 0 ? std::exp(sum.log_sum / double(sum.n)) : 0.0;
}

void scale_exposure(ImageF& img, double ev, const ExecContext& ctx) {
    if (ev == 0.0) return;
    const float scale = float(std::exp2(ev));
    parallel_tiles(img.roi(), ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y) {
            float* p = img.pixel(t.roi.x0, y);
            for (int x = t.roi.x0; x < t.roi.x1; ++x, p += img.channels())
                for (int c = 0; c < 3; ++c) p[c] *= scale;
        }
    });
}

double expose(ImageF& img, const ExposureSettings& settings, const ExecContext& ctx,
              bool skip_black) {
    double ev = settings.exposure_ev;
    if (settings.auto_exposure) {
        const double lavg = log_average_luminance(img, ctx, skip_black);
        // Scale by key / L_avg (Reinhard's eq. 2); a black image is left as it is.
        if (lavg > 1e-5) ev += std::log2(settings.key / lavg);
    }
    scale_exposure(img, ev, ctx);
    return ev;
}

}  // namespace sunshift::post
