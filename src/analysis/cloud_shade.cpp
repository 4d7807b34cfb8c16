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
// The decision is taken on the photo box-averaged to about 400 rows (its statistics need no
// more); only a photo with shade pays for the full-size pass (3.8 MP: 18 ms without shade,
// 170 ms with it, on 2 cores).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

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

// ln of the linear blue of `display`, box-averaged over h / 200 pixels (at least 1), and
// the display saturation (max - min) / max.
void blue_and_saturation(const ImageF& display, const ExecContext& ctx, ImageF& log_blue, ImageF* saturation) {
    const int w = display.width(), h = display.height();
    ImageF blue(w, h, 1, 0.0f);
    if (saturation) *saturation = ImageF(w, h, 1, 0.0f);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const float* p = display.pixel(x, y);
                blue.at(x, y, 0) = srgb_to_linear_f(p[2]);
                if (saturation) {
                    const float mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
                    saturation->at(x, y, 0) = mx > 0.0f ? (mx - mn) / mx : 0.0f;
                }
            }
    });
    log_blue = imaging::box_filter(blue, std::max(1, int(std::lround(h / 200.0))), ctx);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* row = log_blue.row(y);
            for (int x = 0; x < w; ++x) row[x] = std::log(std::max(row[x], 1e-4f));
        }
    });
}

}  // namespace

void correct_clouds_by_shade(const ImageF& display, const ImageF& sky_mask, const CloudSettings& s,
                             const ExecContext& ctx, ImageF& cloud_binary, CloudStats& st) {
    const int w = display.width(), h = display.height();
    if (!s.shade || w < 8 || h < 8) return;
    // The decision is taken at about 400 rows (the photo box-averaged by k, the masks read at
    // each block's centre): its statistics need no more, and the full-size work below is
    // done only for a photo that has shade.
    const int k = std::max(1, h / 400);
    const ImageF small = k > 1 ? imaging::downsample(display, k, ctx) : display;
    const int sw = small.width(), sh = small.height();
    ImageF sky_s(sw, sh, 1, 0.0f), cloud_s(sw, sh, 1, 0.0f);
    for (int y = 0; y < sh; ++y)
        for (int x = 0; x < sw; ++x) {
            const int fx = std::min(w - 1, x * k + k / 2), fy = std::min(h - 1, y * k + k / 2);
            sky_s.at(x, y, 0) = sky_mask.at(fx, fy, 0);
            cloud_s.at(x, y, 0) = cloud_binary.at(fx, fy, 0);
        }
    ImageF b, sat;
    blue_and_saturation(small, ctx, b, &sat);

    // Histogram of b over the clear sky (bins over [ln 1e-4, 0]); per-tile partials on the
    // fixed reduction grid, combined in tile order (deterministic_reduce).
    constexpr int kBins = 256;
    const double lo = std::log(1e-4), hi = 0.0;
    const auto bin_of = [&](double v) { return std::clamp(int((v - lo) / (hi - lo) * kBins), 0, kBins - 1); };
    struct Counts {
        std::int64_t sky = 0, clear = 0;
        std::vector<double> hist;
    };
    const Counts counts = deterministic_reduce(
        small.roi(), ctx, Counts{0, 0, std::vector<double>(kBins, 0.0)},
        [&](const Roi& roi) {
            Counts c{0, 0, std::vector<double>(kBins, 0.0)};
            for (int y = roi.y0; y < roi.y1; ++y)
                for (int x = roi.x0; x < roi.x1; ++x) {
                    if (sky_s.at(x, y, 0) < 0.5f) continue;
                    ++c.sky;
                    if (cloud_s.at(x, y, 0) > 0.5f) continue;
                    ++c.clear;
                    c.hist[std::size_t(bin_of(b.at(x, y, 0)))] += 1.0;
                }
            return c;
        },
        [](Counts a, const Counts& c) {
            a.sky += c.sky;
            a.clear += c.clear;
            for (std::size_t i = 0; i < a.hist.size(); ++i) a.hist[i] += c.hist[i];
            return a;
        });
    if (counts.sky == 0 || double(counts.clear) < 0.05 * double(counts.sky)) return;
    const double t = lo + (hi - lo) * otsu_bin(counts.hist) / kBins;

    // The classes' means, saturations and the boundary's sharpness (interior pixels).
    struct Classes {
        double n_dark = 0, sum_dark = 0, sat_dark = 0, n_bright = 0, sum_bright = 0, sat_bright = 0;
        std::vector<float> edge;
    };
    Classes cl = deterministic_reduce(
        small.roi(), ctx, Classes{},
        [&](const Roi& roi) {
            Classes c;
            for (int y = std::max(1, roi.y0); y < std::min(sh - 1, roi.y1); ++y)
                for (int x = std::max(1, roi.x0); x < std::min(sw - 1, roi.x1); ++x) {
                    if (sky_s.at(x, y, 0) < 0.5f || cloud_s.at(x, y, 0) > 0.5f) continue;
                    const double v = b.at(x, y, 0);
                    if (v < t) {
                        ++c.n_dark;
                        c.sum_dark += v;
                        c.sat_dark += sat.at(x, y, 0);
                    } else {
                        ++c.n_bright;
                        c.sum_bright += v;
                        c.sat_bright += sat.at(x, y, 0);
                    }
                    if (std::fabs(v - t) < 0.1) {
                        const double gx = 0.5 * (b.at(x + 1, y, 0) - b.at(x - 1, y, 0));
                        const double gy = 0.5 * (b.at(x, y + 1, 0) - b.at(x, y - 1, 0));
                        c.edge.push_back(float(std::hypot(gx, gy) * sh));
                    }
                }
            return c;
        },
        [](Classes a, const Classes& c) {
            a.n_dark += c.n_dark;
            a.sum_dark += c.sum_dark;
            a.sat_dark += c.sat_dark;
            a.n_bright += c.n_bright;
            a.sum_bright += c.sum_bright;
            a.sat_bright += c.sat_bright;
            a.edge.insert(a.edge.end(), c.edge.begin(), c.edge.end());
            return a;
        });
    if (cl.n_dark < 1 || cl.n_bright < 1 || cl.edge.empty()) return;
    // The median is a value, whatever order the tiles' samples came in.
    std::nth_element(cl.edge.begin(), cl.edge.begin() + std::ptrdiff_t(cl.edge.size() / 2), cl.edge.end());
    st.shade_contrast = std::exp(cl.sum_bright / cl.n_bright - cl.sum_dark / cl.n_dark);
    st.shade_edge = cl.edge[cl.edge.size() / 2];
    const bool contrast = st.shade_contrast >= 1.0 / s.shade_ratio;
    const bool grey = cl.sat_dark / cl.n_dark <= cl.sat_bright / cl.n_bright + 0.1;
    const bool sharp = st.shade_edge >= s.shade_edge;
    if (!(contrast && grey && sharp && cl.n_dark >= 0.02 * double(counts.sky))) return;
    st.shade_applied = true;

    // At full size: the clear sky pixels darker than t are cloud.
    ImageF full_b;
    blue_and_saturation(display, ctx, full_b, nullptr);
    std::vector<std::int64_t> row_to(static_cast<std::size_t>(h), 0), row_sky(static_cast<std::size_t>(h), 0);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* m = sky_mask.row(y);
            const float* bv = full_b.row(y);
            float* c = cloud_binary.row(y);
            for (int x = 0; x < w; ++x) {
                if (m[x] < 0.5f) continue;
                ++row_sky[std::size_t(y)];
                if (c[x] <= 0.5f && bv[x] < t) {
                    c[x] = 1.0f;
                    ++row_to[std::size_t(y)];
                }
            }
        }
    });
    std::int64_t sky = 0;
    for (int y = 0; y < h; ++y) {
        st.shade_to_cloud_px += row_to[std::size_t(y)];
        sky += row_sky[std::size_t(y)];
    }
    st.cloud_fraction = std::min(1.0, st.cloud_fraction + double(st.shade_to_cloud_px) / double(std::max<std::int64_t>(1, sky)));
}

}  // namespace sunshift::analysis
