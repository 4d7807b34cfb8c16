// Display encoding for the analysis (the paper's thresholds are on sRGB-encoded values) and
// the colour statistics for recolouring.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

#include "imaging/filters.h"

namespace sunshift::analysis {

ImageF display_encode(const ImageF& linear, const ExecContext& ctx) {
    // 65536-entry table of the sRGB encoding at linear k / 65535: an 8-bit source's linear
    // values encode back to within 0.1 code value of their original codes (above code 2;
    // below it, within 0.5).
    static const std::vector<float> table = [] {
        std::vector<float> t(65536);
        for (int k = 0; k < 65536; ++k) t[std::size_t(k)] = float(linear_to_srgb(k / 65535.0));
        return t;
    }();
    const int w = linear.width(), h = linear.height(), c = linear.channels();
    ImageF out(w, h, c);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* in = linear.row(y);
            float* o = out.row(y);
            for (int i = 0; i < w * c; ++i) {
                const float v = std::clamp(in[i], 0.0f, 1.0f);
                o[i] = table[std::size_t(v * 65535.0f + 0.5f)];
            }
        }
    });
    return out;
}

ColorStats color_statistics(const ImageF& linear, const ImageF& alpha, const ImageF& sun,
                            const ExecContext& ctx) {
    // Sums in double per 64-px tile, combined in tile order: bit-identical for any thread
    // count. Index: 0 sky weight, 1-3 sky RGB, 4 fg weight, 5-7 fg RGB, 8-10 sky lab,
    // 11-13 sky lab^2, 14 sun luminance.
    using Sums = std::array<double, 15>;
    const Sums s = deterministic_reduce(
        linear.roi(), ctx, Sums{},
        [&](const Roi& r) {
            Sums p{};
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x) {
                    const float* px = linear.pixel(x, y);
                    const double a = alpha.at(x, y, 0);
                    const double rgb[3] = {px[0], px[1], px[2]};
                    p[0] += a;
                    p[4] += 1.0 - a;
                    for (int c = 0; c < 3; ++c) {
                        p[1 + c] += a * rgb[c];
                        p[5 + c] += (1.0 - a) * rgb[c];
                    }
                    if (a > 0.0) {
                        double lab[3];
                        rgb_to_lab(rgb, lab);
                        for (int c = 0; c < 3; ++c) {
                            p[8 + c] += a * lab[c];
                            p[11 + c] += a * lab[c] * lab[c];
                        }
                    }
                    if (!sun.empty() && sun.at(x, y, 0) > 0.5f) p[14] += luminance(px);
                }
            return p;
        },
        [](Sums a, const Sums& b) {
            for (std::size_t i = 0; i < a.size(); ++i) a[i] += b[i];
            return a;
        });
    ColorStats st;
    for (int c = 0; c < 3; ++c) {
        st.sky_mean[std::size_t(c)] = s[0] > 0 ? s[1 + std::size_t(c)] / s[0] : 0.0;
        st.foreground_mean[std::size_t(c)] = s[4] > 0 ? s[5 + std::size_t(c)] / s[4] : 0.0;
        const double m = s[0] > 0 ? s[8 + std::size_t(c)] / s[0] : 0.0;
        st.sky_lab_mean[std::size_t(c)] = m;
        st.sky_lab_std[std::size_t(c)] =
            s[0] > 0 ? std::sqrt(std::max(0.0, s[11 + std::size_t(c)] / s[0] - m * m)) : 0.0;
    }
    st.sun_power = s[14] / (double(linear.width()) * linear.height());
    return st;
}

}  // namespace sunshift::analysis
