// Shade correction of the cloud mask (beyond the paper): dark cloud is cloud.
//
// HYTA's colour test and the texture correction miss a cloud's shaded base, a dark deck or a
// dusk cumulus seen against a brighter sky: lit by the blue sky it is as blue as the sky
// (B / R 1.05-1.3) and often as smooth. What gives it away is how dark it is, in the blue
// channel, next to the clear sky around it, and the edge between the two: clear sky changes
// smoothly (over tens of degrees), a cloud's outline is sharp.
//
// Over the sky pixels still called clear, with b = ln B (linear blue, box-averaged over
// h / 200 pixels: noise and JPEG blocking):
//  - Otsu's threshold t on the histogram of b splits them into a dark and a bright class;
//  - the split is shade when all of these hold:
//      the classes' mean blues differ by at least 1 / shade_ratio (a factor 2.5 by default:
//        the clear sky's own range from zenith to horizon stays within it, except near the
//        sun and at twilight, which the next two tests catch);
//      the dark class is no more saturated than the bright one plus 0.1 (a deep blue zenith
//        darker than the sun's whitish aureole is clear sky, not shade);
//      the boundary between them is sharp: the median of |grad b| x h over the clear pixels
//        within 0.1 of t is at least shade_edge (log units per frame height; a twilight
//        gradient is 2-3, a cloud's outline tens);
//      the dark class is at least 2 % of the sky;
//  - then the dark class is cloud.
// Needs 5 % of the sky clear (an overcast is cloud already). Bright clouds are HYTA's job.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <sunshift/core/color.h>

#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

// Otsu (1979): the bin t maximising the between-class variance of hist[< t] and hist[>= t].
int otsu_bin(const std::vector<double>& hist) {
    double n = 0.0, m = 0.0;
    for (std::size_t i = 0; i < hist.size(); ++i) {
        n += hist[i];
        m += double(i) * hist[i];
    }
    int best = int(hist.size() / 2);
    double best_var = -1.0, n0 = 0.0, m0 = 0.0;
    for (std::size_t t = 1; t < hist.size(); ++t) {
        n0 += hist[t - 1];
        m0 += double(t - 1) * hist[t - 1];
        const double n1 = n - n0;
        if (n0 <= 0.0 || n1 <= 0.0) continue;
        const double d = m0 / n0 - (m - m0) / n1;
        const double var = n0 * n1 * d * d;
        if (var > best_var) {
            best_var = var;
            best = int(t);
        }
    }
    return best;
}

}  // namespace

void correct_clouds_by_shade(const ImageF& display, const ImageF& sky_mask, const CloudSettings& s,
                             const ExecContext& ctx, ImageF& cloud_binary, CloudStats& st) {
    const int w = display.width(), h = display.height();
    if (!s.shade || w < 8 || h < 8) return;
    // ln of the linear blue and the saturation, box-averaged.
    ImageF blue(w, h, 1, 0.0f), sat(w, h, 1, 0.0f);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const float* p = display.pixel(x, y);
                blue.at(x, y, 0) = srgb_to_linear_f(p[2]);
                const float mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
                sat.at(x, y, 0) = mx > 0.0f ? (mx - mn) / mx : 0.0f;
            }
    });
    const int r = std::max(1, int(std::lround(h / 200.0)));
    ImageF b = imaging::box_filter(blue, r, ctx);
    const ImageF sat_s = imaging::box_filter(sat, r, ctx);
    for (float& v : b.data()) v = std::log(std::max(v, 1e-4f));

    // Histogram of b over the clear sky (bins over [ln 1e-4, 0]), in row order.
    constexpr int kBins = 256;
    const double lo = std::log(1e-4), hi = 0.0;
    const auto bin_of = [&](double v) { return std::clamp(int((v - lo) / (hi - lo) * kBins), 0, kBins - 1); };
    std::vector<double> hist(kBins, 0.0);
    std::int64_t sky = 0, clear = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (sky_mask.at(x, y, 0) < 0.5f) continue;
            ++sky;
            if (cloud_binary.at(x, y, 0) > 0.5f) continue;
            ++clear;
            hist[std::size_t(bin_of(b.at(x, y, 0)))] += 1.0;
        }
    if (sky == 0 || double(clear) < 0.05 * double(sky)) return;
    const double t = lo + (hi - lo) * otsu_bin(hist) / kBins;

    // The classes' means, saturations and the boundary's sharpness.
    double n_dark = 0, sum_dark = 0, sat_dark = 0, n_bright = 0, sum_bright = 0, sat_bright = 0;
    std::vector<float> edge;
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            if (sky_mask.at(x, y, 0) < 0.5f || cloud_binary.at(x, y, 0) > 0.5f) continue;
            const double v = b.at(x, y, 0);
            if (v < t) {
                ++n_dark;
                sum_dark += v;
                sat_dark += sat_s.at(x, y, 0);
            } else {
                ++n_bright;
                sum_bright += v;
                sat_bright += sat_s.at(x, y, 0);
            }
            if (std::fabs(v - t) < 0.1) {
                const double gx = 0.5 * (b.at(x + 1, y, 0) - b.at(x - 1, y, 0));
                const double gy = 0.5 * (b.at(x, y + 1, 0) - b.at(x, y - 1, 0));
                edge.push_back(float(std::hypot(gx, gy) * h));
            }
        }
    if (n_dark < 1 || n_bright < 1 || edge.empty()) return;
    std::nth_element(edge.begin(), edge.begin() + edge.size() / 2, edge.end());
    st.shade_contrast = std::exp(sum_bright / n_bright - sum_dark / n_dark);
    st.shade_edge = edge[edge.size() / 2];
    const bool contrast = st.shade_contrast >= 1.0 / s.shade_ratio;
    const bool grey = sat_dark / n_dark <= sat_bright / n_bright + 0.1;
    const bool sharp = st.shade_edge >= s.shade_edge;
    if (!(contrast && grey && sharp && n_dark >= 0.02 * double(sky))) return;
    st.shade_applied = true;

    std::vector<std::int64_t> row_to(static_cast<std::size_t>(h), 0);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* m = sky_mask.row(y);
            const float* bv = b.row(y);
            float* c = cloud_binary.row(y);
            for (int x = 0; x < w; ++x)
                if (m[x] >= 0.5f && c[x] <= 0.5f && bv[x] < t) {
                    c[x] = 1.0f;
                    ++row_to[std::size_t(y)];
                }
        }
    });
    for (std::int64_t n : row_to) st.shade_to_cloud_px += n;
    st.cloud_fraction = std::min(1.0, st.cloud_fraction + double(st.shade_to_cloud_px) / double(sky));
}

}  // namespace sunshift::analysis
