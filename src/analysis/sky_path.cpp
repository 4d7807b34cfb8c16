// The sky border as one optimal path across the image (beyond the paper).
//
// Shen & Wang's border is decided column by column: each column stops at its own first
// strong gradient, so neighbouring columns disagree wherever a cloud edge, a branch or a
// haze band is faint (the staircase and the vertical spikes of the swept mask, the
// rectangular blocks of sky or cloud once relit). Here the border is re-decided for all
// columns at once, as the path b(x) minimising
//
//     E(b) = sum_x [ -sum_{y < b(x)} llr(x, y)  -  mu e(x, b(x))  +  kappa max(0, s(x) - b(x)) ]
//          + sum_x min(lambda |b(x) - b(x-1)|, tau)
//
//  - llr(x, y) = log p(f | sky) - log p(f | ground), clamped to [-4, 4]: the log-likelihood
//    ratio of the pixel's features f under two models learnt from the photo itself, from the
//    swept border (pixels well above it are sky samples, pixels well below it ground
//    samples; a margin of 2 % of the height is left out on both sides). Features, taken as
//    independent (naive Bayes):
//      * colour: a 16^3 histogram of display RGB per class, blurred by [1 2 1] along each
//        axis so nearby colours share evidence, mixed with 2 % of a uniform density;
//      * texture: the mean |dI/dx| + |dI/dy| of the grey image (8-bit units) in a 3 x 3
//        neighbourhood, as a 24-bin histogram of log2(1 + T) per class. Sky is smooth at the
//        pixel scale; vegetation, rock, buildings and ripples are not, even when their
//        colour is the sky's (a hazy range, grey water).
//    Green vegetation (vegetation.h) has llr -4 whatever the models say: where the sweep ran
//    deep through a forest, the forest is in neither training set.
//  - e(x, y) = g / (g + 20), g the vertical grey step |I(y) - I(y - 1)| over 3 columns and 2
//    rows (8-bit units): a border likes to lie on an edge.
//  - rising above s(x), the 80th percentile of the swept rows within 5 % of the width, costs kappa (2) per
//    row on top of the llr: a pixel the sweep (or its extension through cloud) called sky
//    in this column or a neighbour becomes ground only when it is confidently ground
//    (llr < -kappa); a backlit sunset cloud, dark and textured like the ground but less so,
//    is not cut out of the sky.
//  - the transition costs lambda per row of step between neighbouring columns, and at most
//    tau: a skyline may jump at a tree trunk or a building's side, but a jump is paid once.
// Solved exactly by dynamic programming over columns (Viterbi): the L1 transition is a
// distance transform (two passes per column), the truncation a comparison with the
// previous column's minimum plus tau, so the cost is O(W H).
//
// The path may go up anywhere (the sweep ran too deep into sky-coloured ground) but down
// only as far as s(x) and never below a shore
// line that extend_sky_border found: it fills columns that stopped early between deeper
// neighbours, never walks into a lake's reflection or a sky-coloured plain below the sky.
//
// Large photos are solved on a box-averaged copy of at most ~480 rows; each full-resolution
// column then keeps the swept border when it lies within one cell of the path, else takes
// the strongest vertical edge in that band.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/vegetation.h"
#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr int kColourBins = 16;
constexpr int kTextureBins = 24;
constexpr double kTextureLogMax = 6.0;  // log2(1 + 63): textures above 63 share the last bin
constexpr float kLlrClamp = 4.0f;
constexpr double kEdgeScale = 20.0;     // 8-bit grey step at which e = 1/2

inline int colour_bin(const float* p) {
    const auto q = [](float v) { return std::clamp(int(v * kColourBins), 0, kColourBins - 1); };
    return (q(p[0]) * kColourBins + q(p[1])) * kColourBins + q(p[2]);
}

inline int texture_bin(float t) {
    const double v = std::log2(1.0 + std::max(0.0f, t)) / kTextureLogMax;
    return std::clamp(int(v * kTextureBins), 0, kTextureBins - 1);
}

// [1 2 1] / 4 along each axis of a 16^3 histogram (clamped at the ends).
std::vector<double> blur_histogram(const std::vector<double>& h) {
    std::vector<double> a = h, b(h.size());
    const int n = kColourBins;
    const int stride[3] = {n * n, n, 1};
    for (int axis = 0; axis < 3; ++axis) {
        for (int i = 0; i < n * n * n; ++i) {
            const int c = (i / stride[axis]) % n;
            const double lo = a[std::size_t(c > 0 ? i - stride[axis] : i)];
            const double hi = a[std::size_t(c < n - 1 ? i + stride[axis] : i)];
            b[std::size_t(i)] = 0.25 * lo + 0.5 * a[std::size_t(i)] + 0.25 * hi;
        }
        std::swap(a, b);
    }
    return a;
}

// log p per bin of the class density mixed with 2 % of a uniform one: a feature that
// neither class showed then has llr 0 whatever the two classes' sizes (add-k smoothing of the
// counts would hand it to the smaller class).
std::vector<float> log_density(const std::vector<double>& h) {
    constexpr double kUniform = 0.02;
    double total = 0.0;
    for (double v : h) total += v;
    std::vector<float> out(h.size());
    const double u = kUniform / double(h.size());
    for (std::size_t i = 0; i < h.size(); ++i)
        out[i] = float(std::log((1.0 - kUniform) * h[i] / std::max(total, 1.0) + u));
    return out;
}

inline float grey_at(const float* p) { return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]; }

// The working copies, in one pass over the photo: per f x f cell the mean colour, the mean
// grey, and the mean pixel-scale texture |dI/dx| + |dI/dy| of the grey image (8-bit units;
// the forward differences clamp at the photo's edges). Cells at the edges average what they
// hold.
struct WorkingImages {
    ImageF colour, grey, texture;
};

WorkingImages working_images(const ImageF& display, int f, const ExecContext& ctx) {
    const int W = display.width(), H = display.height();
    const int w = (W + f - 1) / f, h = (H + f - 1) / f;
    WorkingImages out{ImageF(w, h, 3, 0.0f), ImageF(w, h, 1, 0.0f), ImageF(w, h, 1, 0.0f)};
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        std::vector<double> sum(std::size_t(w) * 5);
        std::vector<float> g0(static_cast<std::size_t>(W)), g1(static_cast<std::size_t>(W));
        for (int y = y0; y < y1; ++y) {
            std::fill(sum.begin(), sum.end(), 0.0);
            const int Y0 = y * f, Y1 = std::min(H, Y0 + f);
            for (int X = 0; X < W; ++X) g0[std::size_t(X)] = grey_at(display.pixel(X, Y0));
            for (int Y = Y0; Y < Y1; ++Y) {
                const float* pn = display.row(std::min(H - 1, Y + 1));
                for (int X = 0; X < W; ++X) g1[std::size_t(X)] = grey_at(pn + 3 * X);
                const float* p = display.row(Y);
                for (int X = 0; X < W; ++X) {
                    double* c = &sum[std::size_t(X / f) * 5];
                    const float g = g0[std::size_t(X)];
                    c[0] += p[3 * X]; c[1] += p[3 * X + 1]; c[2] += p[3 * X + 2]; c[3] += g;
                    c[4] += std::fabs(g0[std::size_t(std::min(W - 1, X + 1))] - g) + std::fabs(g1[std::size_t(X)] - g);
                }
                std::swap(g0, g1);
            }
            for (int x = 0; x < w; ++x) {
                const double n = double(Y1 - Y0) * (std::min(W, (x + 1) * f) - x * f);
                const double* c = &sum[std::size_t(x) * 5];
                float* o = out.colour.pixel(x, y);
                for (int k = 0; k < 3; ++k) o[k] = float(c[k] / n);
                out.grey.at(x, y, 0) = float(c[3] / n);
                out.texture.at(x, y, 0) = float(255.0 * c[4] / n);
            }
        }
    });
    return out;
}

}  // namespace

SkyBorder refine_border_path(const ImageF& display, const SkyBorder& border,
                             const SkySegmentSettings& s, const ExecContext& ctx) {
    const int W = display.width(), H = display.height();
    SkyBorder out = border;
    out.path_moved_px = 0;
    if (!s.path || W < 8 || H < 8 || int(border.rows.size()) != W) return out;

    // Working copy of at most ~480 rows.
    const int f = std::max(1, int(std::ceil(H / 480.0)));
    WorkingImages work = working_images(display, f, ctx);
    const ImageF& colour = work.colour;
    const ImageF& grey = work.grey;
    const ImageF texture = imaging::box_filter(work.texture, 1, ctx);
    const int w = colour.width(), h = colour.height();

    // The swept border at the working scale (the mean over each cell's columns).
    std::vector<int> b(std::size_t(w), 0);
    for (int x = 0; x < w; ++x) {
        double sum = 0.0;
        int n = 0;
        for (int X = x * f; X < std::min(W, (x + 1) * f); ++X, ++n) sum += border.rows[std::size_t(X)];
        b[std::size_t(x)] = std::clamp(int(std::lround(sum / std::max(1, n) / f)), 0, h);
    }

    // Training samples, conservative on both sides: sky above the high swept rows within 5 %
    // of the width, ground below the deep ones (a column that stopped early on a cloud edge
    // or ran deep through a gap says little of its neighbours), each with a margin of 2 % of
    // the height. "High" and "deep" are the 20th and 80th percentiles of the window, so a
    // few columns that ran through a forest to the bottom do not hide the forest.
    const int reach = std::max(1, int(std::lround(0.05 * w)));
    std::vector<int> highest(static_cast<std::size_t>(w)), deepest(static_cast<std::size_t>(w));
    std::vector<int> window;
    for (int x = 0; x < w; ++x) {
        window.assign(b.begin() + std::max(0, x - reach), b.begin() + std::min(w, x + reach + 1));
        std::sort(window.begin(), window.end());
        highest[std::size_t(x)] = window[std::size_t(0.2 * double(window.size() - 1))];
        deepest[std::size_t(x)] = window[std::size_t(std::ceil(0.8 * double(window.size() - 1)))];
    }
    const int margin = std::max(2, int(std::lround(0.02 * h)));
    std::vector<double> hc_sky(kColourBins * kColourBins * kColourBins, 0.0), hc_ground = hc_sky;
    std::vector<double> ht_sky(kTextureBins, 0.0), ht_ground = ht_sky;
    double n_sky = 0.0, n_ground = 0.0;
    for (int y = 0; y < h; ++y) {
        const float* p = colour.row(y);
        const float* t = texture.row(y);
        for (int x = 0; x < w; ++x) {
            if (y < highest[std::size_t(x)] - margin) {
                hc_sky[std::size_t(colour_bin(p + 3 * x))] += 1.0;
                ht_sky[std::size_t(texture_bin(t[x]))] += 1.0;
                n_sky += 1.0;
            } else if (y >= deepest[std::size_t(x)] + margin) {
                hc_ground[std::size_t(colour_bin(p + 3 * x))] += 1.0;
                ht_ground[std::size_t(texture_bin(t[x]))] += 1.0;
                n_ground += 1.0;
            }
        }
    }
    // Both classes must be there (1 % of the pixels each), or there is nothing to learn.
    if (n_sky < 0.01 * w * h || n_ground < 0.01 * w * h) return out;
    const std::vector<float> lc_sky = log_density(blur_histogram(hc_sky));
    const std::vector<float> lc_ground = log_density(blur_histogram(hc_ground));
    const std::vector<float> lt_sky = log_density(ht_sky), lt_ground = log_density(ht_ground);

    // Prefix sums of llr down each column: P[x][y] = sum_{r < y} llr(x, r), and the edge term.
    const std::size_t stride = std::size_t(h) + 1;
    std::vector<float> prefix(std::size_t(w) * stride, 0.0f), edge(std::size_t(w) * stride, 0.0f);
    imaging::parallel_ranges(w, ctx, [&](int x0, int x1) {
        for (int x = x0; x < x1; ++x) {
            float* P = &prefix[std::size_t(x) * stride];
            float* E = &edge[std::size_t(x) * stride];
            double acc = 0.0;
            for (int y = 0; y < h; ++y) {
                const float* p = colour.pixel(x, y);
                const int cb = colour_bin(p), tb = texture_bin(texture.at(x, y, 0));
                const float llr = (lc_sky[std::size_t(cb)] - lc_ground[std::size_t(cb)]) +
                                  (lt_sky[std::size_t(tb)] - lt_ground[std::size_t(tb)]);
                // Vegetation is never sky, whatever the two models learnt.
                const bool green = detail::is_green(p[0], p[1], p[2]);
                acc += green ? -kLlrClamp : std::clamp(llr, -kLlrClamp, kLlrClamp);
                P[y + 1] = float(acc);
            }
            for (int y = 1; y < h; ++y) {
                double g = 0.0;
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = std::clamp(x + dx, 0, w - 1);
                    g += std::fabs(grey.at(xx, y, 0) - grey.at(xx, y - 1, 0));
                }
                g *= 255.0 / 3.0;
                E[y] = float(g / (g + kEdgeScale));
            }
        }
    });

    // Deepest row the path may reach per column: the deepest swept row nearby, never below
    // a shore line.
    std::vector<int> lowest = deepest;
    if (!border.barrier.empty())
        for (int x = 0; x < w; ++x) {
            int bar = H;
            for (int X = x * f; X < std::min(W, (x + 1) * f); ++X) bar = std::min(bar, border.barrier[std::size_t(X)]);
            lowest[std::size_t(x)] = std::min(lowest[std::size_t(x)], std::max(b[std::size_t(x)], bar / f));
        }

    // Viterbi over columns; states y in [0, h].
    const double lambda = s.path_lambda, tau = s.path_tau * h, mu = s.path_edge;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<double> cost(stride), next(stride), dt(stride);
    std::vector<int> arg(stride);
    std::vector<int> from(std::size_t(w) * stride, 0);
    const double rise = s.path_rise;
    const auto unary = [&](int x, int y) -> double {
        if (y > lowest[std::size_t(x)]) return kInf;
        const int bx = deepest[std::size_t(x)];
        return -double(prefix[std::size_t(x) * stride + std::size_t(y)]) -
               mu * double(edge[std::size_t(x) * stride + std::size_t(y)]) + rise * std::max(0, bx - y);
    };
    for (int y = 0; y <= h; ++y) cost[std::size_t(y)] = unary(0, y);
    for (int x = 1; x < w; ++x) {
        // L1 distance transform of cost with slope lambda, tracking the argmin.
        for (int y = 0; y <= h; ++y) { dt[std::size_t(y)] = cost[std::size_t(y)]; arg[std::size_t(y)] = y; }
        for (int y = 1; y <= h; ++y)
            if (dt[std::size_t(y - 1)] + lambda < dt[std::size_t(y)]) {
                dt[std::size_t(y)] = dt[std::size_t(y - 1)] + lambda;
                arg[std::size_t(y)] = arg[std::size_t(y - 1)];
            }
        for (int y = h - 1; y >= 0; --y)
            if (dt[std::size_t(y + 1)] + lambda < dt[std::size_t(y)]) {
                dt[std::size_t(y)] = dt[std::size_t(y + 1)] + lambda;
                arg[std::size_t(y)] = arg[std::size_t(y + 1)];
            }
        int best = 0;
        for (int y = 1; y <= h; ++y)
            if (cost[std::size_t(y)] < cost[std::size_t(best)]) best = y;
        const double jump = cost[std::size_t(best)] + tau;
        int* fr = &from[std::size_t(x) * stride];
        for (int y = 0; y <= h; ++y) {
            double c = dt[std::size_t(y)];
            int a = arg[std::size_t(y)];
            if (jump < c) { c = jump; a = best; }
            next[std::size_t(y)] = c + unary(x, y);
            fr[y] = a;
        }
        std::swap(cost, next);
    }
    std::vector<int> path(static_cast<std::size_t>(w));
    int y = 0;
    for (int k = 1; k <= h; ++k)
        if (cost[std::size_t(k)] < cost[std::size_t(y)]) y = k;
    for (int x = w - 1; x >= 0; --x) {
        path[std::size_t(x)] = y;
        if (x > 0) y = from[std::size_t(x) * stride + std::size_t(y)];
    }

    // Back to full resolution: keep the swept row within one cell of the path, else the
    // strongest vertical edge in that band.
    for (int X = 0; X < W; ++X) {
        const int x = std::min(w - 1, X / f);
        const int p = path[std::size_t(x)];
        int row;
        if (f == 1) {
            row = p;
        } else if (p == 0 || p == h) {
            row = p == 0 ? 0 : H;
        } else {
            const int lo = std::max(1, (p - 1) * f), hi = std::min(H - 1, (p + 1) * f);
            const int swept = border.rows[std::size_t(X)];
            if (swept >= lo && swept <= hi) {
                row = swept;
            } else {
                row = p * f;
                float best = -1.0f;
                for (int Y = lo; Y <= hi; ++Y) {
                    const float g = std::fabs(grey_at(display.pixel(X, Y)) - grey_at(display.pixel(X, Y - 1)));
                    if (g > best) { best = g; row = Y; }
                }
            }
        }
        out.path_moved_px += std::abs(row - border.rows[std::size_t(X)]);
        out.rows[std::size_t(X)] = row;
    }
    return out;
}

}  // namespace sunshift::analysis
