// Whole-image statistics by deterministic reduction.
#include <sunshift/core/stats.h>

#include <algorithm>
#include <limits>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

namespace sunshift {
namespace {

struct Partial {
    std::array<double, 3> sum{};
    std::array<double, 3> min{};
    std::array<double, 3> max{};
    double lum = 0.0;
    std::int64_t clipped = 0;
};

}  // namespace

ImageStats image_stats(const ImageF& img, const ExecContext& ctx) {
    ImageStats out;
    if (img.empty() || img.channels() < 3) return out;
    Partial identity;
    identity.min.fill(std::numeric_limits<double>::infinity());
    identity.max.fill(-std::numeric_limits<double>::infinity());
    const Partial total = deterministic_reduce(
        img.roi(), ctx, identity,
        [&](const Roi& r) {
            Partial p = identity;
            for (int y = r.y0; y < r.y1; ++y) {
                const float* q = img.pixel(r.x0, y);
                for (int x = r.x0; x < r.x1; ++x, q += img.channels()) {
                    bool clipped = false;
                    for (int c = 0; c < 3; ++c) {
                        p.sum[std::size_t(c)] += q[c];
                        p.min[std::size_t(c)] = std::min(p.min[std::size_t(c)], double(q[c]));
                        p.max[std::size_t(c)] = std::max(p.max[std::size_t(c)], double(q[c]));
                        clipped = clipped || q[c] >= 1.0f;
                    }
                    p.lum += kLumR * q[0] + kLumG * q[1] + kLumB * q[2];
                    p.clipped += clipped ? 1 : 0;
                }
            }
            return p;
        },
        [](Partial a, const Partial& b) {
            for (std::size_t c = 0; c < 3; ++c) {
                a.sum[c] += b.sum[c];
                a.min[c] = std::min(a.min[c], b.min[c]);
                a.max[c] = std::max(a.max[c], b.max[c]);
            }
            a.lum += b.lum;
            a.clipped += b.clipped;
            return a;
        });
    out.pixels = img.roi().npixels();
    const double n = double(out.pixels);
    for (std::size_t c = 0; c < 3; ++c) {
        out.mean[c] = total.sum[c] / n;
        out.min[c] = total.min[c];
        out.max[c] = total.max[c];
    }
    out.mean_luminance = total.lum / n;
    out.clipped_fraction = double(total.clipped) / n;
    return out;
}

}  // namespace sunshift
