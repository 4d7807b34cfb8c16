// The sky border of Shen & Wang (2013) as the paper uses it (section 4.4).
//
// For a gradient threshold t the border b_t(x) is the first row of column x whose gradient
// magnitude exceeds t; pixels above it are sky, the rest ground. The chosen t maximises
//     J_t = 1 / (gamma |S_s| + |S_g| + gamma l1_s + l1_g),
// |S| the determinant and l1 the largest eigenvalue of a class's RGB covariance (8-bit
// display units), gamma = 2 favouring a homogeneous sky. The paper's changes: gradients are
// reset to 0 where blue > 128 (clouds then do not stop the border) and the border is
// median-filtered.
//
// One pass, not one per threshold: walking down a column, the running maximum of the
// gradient only grows, so the thresholds it passes are assigned in increasing order, each
// exactly once, at the row where it is first exceeded. The colour sums (count, RGB, the six
// second moments) of the rows above are known at that moment, so every threshold's sky sums
// accumulate in the same walk; ground sums are the totals minus the sky's. Columns are
// processed in fixed blocks of 64 whose partials are added in block order (deterministic).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <sunshift/core/mat3.h>

#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr int kMoments = 10;  // n, r, g, b, rr, rg, rb, gg, gb, bb
using Moments = std::array<double, kMoments>;

void add_pixel(Moments& m, double r, double g, double b) {
    m[0] += 1.0;
    m[1] += r; m[2] += g; m[3] += b;
    m[4] += r * r; m[5] += r * g; m[6] += r * b;
    m[7] += g * g; m[8] += g * b; m[9] += b * b;
}

// Covariance (row-major 3x3) of the pixels summed in m (m[0] > 0).
void covariance(const Moments& m, double c[9]) {
    const double n = m[0], mr = m[1] / n, mg = m[2] / n, mb = m[3] / n;
    c[0] = m[4] / n - mr * mr;
    c[1] = c[3] = m[5] / n - mr * mg;
    c[2] = c[6] = m[6] / n - mr * mb;
    c[4] = m[7] / n - mg * mg;
    c[5] = c[7] = m[8] / n - mg * mb;
    c[8] = m[9] / n - mb * mb;
}

// Largest eigenvalue of a symmetric 3x3 matrix: the trigonometric solution of the
// characteristic cubic (Smith 1961).
double largest_eigenvalue(const double c[9]) {
    const double p1 = c[1] * c[1] + c[2] * c[2] + c[5] * c[5];
    const double q = (c[0] + c[4] + c[8]) / 3.0;
    if (p1 <= 1e-300) return std::max({c[0], c[4], c[8]});
    const double p2 = (c[0] - q) * (c[0] - q) + (c[4] - q) * (c[4] - q) +
                      (c[8] - q) * (c[8] - q) + 2.0 * p1;
    const double p = std::sqrt(p2 / 6.0);
    double b[9];
    for (int i = 0; i < 9; ++i) b[i] = (c[i] - (i % 4 == 0 ? q : 0.0)) / p;
    const double r = std::clamp(det3(b) / 2.0, -1.0, 1.0);
    const double phi = std::acos(r) / 3.0;
    return q + 2.0 * p * std::cos(phi);
}

// Sobel gradient magnitude of the grey image at (x, y), borders clamped; 8-bit units.
inline float sobel(const ImageF& g, int x, int y) {
    const int w = g.width(), h = g.height();
    const int xm = std::max(0, x - 1), xp = std::min(w - 1, x + 1);
    const float* rm = g.row(std::max(0, y - 1));
    const float* r0 = g.row(y);
    const float* rp = g.row(std::min(h - 1, y + 1));
    const float gx = (rm[xp] + 2.0f * r0[xp] + rp[xp]) - (rm[xm] + 2.0f * r0[xm] + rp[xm]);
    const float gy = (rp[xm] + 2.0f * rp[x] + rp[xp]) - (rm[xm] + 2.0f * rm[x] + rm[xp]);
    return std::sqrt(gx * gx + gy * gy);
}

}  // namespace

double border_energy(const double sky_cov[9], const double ground_cov[9], double gamma) {
    const double d = gamma * std::fabs(det3(sky_cov)) + std::fabs(det3(ground_cov)) +
                     gamma * std::fabs(largest_eigenvalue(sky_cov)) +
                     std::fabs(largest_eigenvalue(ground_cov));
    return d > 0.0 ? 1.0 / d : 0.0;
}

namespace {

// Pixels that look like sky or cloud: blue-dominant, or bright and unsaturated (cloud).
double sky_like_pixels(const ImageF& display) {
    double n = 0.0;
    for (int y = 0; y < display.height(); ++y) {
        const float* p = display.row(y);
        for (int x = 0; x < display.width(); ++x) {
            const float r = p[3 * x], g = p[3 * x + 1], bl = p[3 * x + 2];
            const float mx = std::max({r, g, bl}), mn = std::min({r, g, bl});
            const float l = 0.299f * r + 0.587f * g + 0.114f * bl;
            const bool blue = bl > r && bl >= 0.9f * g;
            const bool cloud = l > 0.55f && mx - mn < 0.15f * mx;
            n += blue || cloud;
        }
    }
    return n;
}

// The best mirror axis of the grey image: a calm lake or sea reflects what stands above
// its shore line, so the strip of D rows above row y0, flipped, matches the strip below it.
// Score: the normalised cross-correlation of the two strips (each mean-subtracted), at
// about 300 rows (box-downsampled), D = 8 % of the height, y0 over the middle 80 %. A sky
// or a cloud field has no such axis; a smooth vertical gradient correlates negatively.
double mirror_score(const ImageF& grey, const ExecContext& ctx) {
    const int f = std::max(1, grey.height() / 300);
    const ImageF small = f > 1 ? imaging::downsample(grey, f, ctx) : grey;
    const int w = small.width(), h = small.height(), d = std::max(4, int(0.08 * h));
    // Horizontal detail only: each pixel less the mean of its row over +-r columns (r 3 % of
    // the width), so that a brightness profile symmetric about y0 (a glow, a band of haze)
    // does not pass for a reflection; what a reflection keeps is the shapes along the shore.
    const int r = std::max(2, int(0.03 * w));
    ImageF g(w, h, 1, 0.0f);
    std::vector<double> pre(std::size_t(w) + 1, 0.0);  // prefix sums of the row
    for (int y = 0; y < h; ++y) {
        const float* in = small.row(y);
        float* o = g.row(y);
        for (int x = 0; x < w; ++x) pre[std::size_t(x) + 1] = pre[std::size_t(x)] + in[x];
        for (int x = 0; x < w; ++x) {
            const int x0 = std::max(0, x - r), x1 = std::min(w, x + r + 1);
            o[x] = float(in[x] - (pre[std::size_t(x1)] - pre[std::size_t(x0)]) / (x1 - x0));
        }
    }
    double best = -1.0;
    for (int y0 = std::max(d, int(0.1 * h)); y0 < std::min(h - d, int(0.9 * h)); ++y0) {
        double sa = 0, sb = 0, n = 0;
        for (int k = 1; k <= d; ++k) {
            const float* a = g.row(y0 - k);
            const float* b = g.row(y0 + k);
            for (int x = 0; x < w; ++x) { sa += a[x]; sb += b[x]; n += 1; }
        }
        const double ma = sa / n, mb = sb / n;
        double ab = 0, aa = 0, bb = 0;
        for (int k = 1; k <= d; ++k) {
            const float* a = g.row(y0 - k);
            const float* b = g.row(y0 + k);
            for (int x = 0; x < w; ++x) {
                const double u = a[x] - ma, v = b[x] - mb;
                ab += u * v; aa += u * u; bb += v * v;
            }
        }
        const double score = aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
        best = std::max(best, score);
    }
    return best;
}

SkyBorder sweep(const ImageF& display, const SkySegmentSettings& s, const ExecContext& ctx) {
    const int w = display.width(), h = display.height();
    SkyBorder out;
    out.rows.assign(std::size_t(w), 0);
    if (w == 0 || h == 0) return out;
    int nt = int(std::floor((s.t_max - s.t_min) / s.t_step + 1e-9)) + 1;
    nt = std::max(nt, 1);
    std::vector<double> thresholds(static_cast<std::size_t>(nt));
    for (int k = 0; k < nt; ++k) thresholds[std::size_t(k)] = s.t_min + k * s.t_step;

    // Grey in 8-bit units, the image the gradient is taken of.
    ImageF grey = imaging::grey_of(display, ctx);
    for (float& v : grey.data()) v *= 255.0f;
    const float blue_reset = float(s.blue_reset / 255.0);

    // borders[k * w + x] = b_{t_k}(x).
    std::vector<int> borders(std::size_t(nt) * std::size_t(w), h);
    constexpr int kBlock = 64;
    const int blocks = (w + kBlock - 1) / kBlock;
    // Per block: sky moments per threshold, then the block's totals.
    std::vector<Moments> partial(std::size_t(blocks) * std::size_t(nt + 1), Moments{});
    imaging::parallel_ranges(blocks, ctx, [&](int b0, int b1) {
        std::vector<Moments> col(kBlock);
        std::vector<int> next(kBlock);
        for (int b = b0; b < b1; ++b) {
            const int x0 = b * kBlock, x1 = std::min(w, x0 + kBlock), n = x1 - x0;
            std::fill(col.begin(), col.end(), Moments{});
            std::fill(next.begin(), next.end(), 0);
            Moments* sky = &partial[std::size_t(b) * std::size_t(nt + 1)];
            for (int y = 0; y < h; ++y) {
                const float* p = display.row(y);
                for (int i = 0; i < n; ++i) {
                    const int x = x0 + i;
                    int& k = next[std::size_t(i)];
                    if (k < nt) {
                        const float blue = p[3 * x + 2];
                        const float g = blue > blue_reset ? 0.0f : sobel(grey, x, y);
                        if (g > thresholds[std::size_t(k)]) {
                            // Rows above y are sky for every threshold below g.
                            const Moments& m = col[std::size_t(i)];
                            while (k < nt && g > thresholds[std::size_t(k)]) {
                                borders[std::size_t(k) * w + x] = y;
                                for (int j = 0; j < kMoments; ++j) sky[k][j] += m[j];
                                ++k;
                            }
                        }
                    }
                    add_pixel(col[std::size_t(i)], 255.0 * p[3 * x], 255.0 * p[3 * x + 1],
                              255.0 * p[3 * x + 2]);
                }
            }
            for (int i = 0; i < n; ++i) {
                const Moments& m = col[std::size_t(i)];
                for (int k = next[std::size_t(i)]; k < nt; ++k)
                    for (int j = 0; j < kMoments; ++j) sky[k][j] += m[j];
                for (int j = 0; j < kMoments; ++j) sky[nt][j] += m[j];
            }
        }
    });
    std::vector<Moments> sky(std::size_t(nt + 1), Moments{});
    for (int b = 0; b < blocks; ++b)
        for (int k = 0; k <= nt; ++k)
            for (int j = 0; j < kMoments; ++j)
                sky[std::size_t(k)][j] += partial[std::size_t(b) * (nt + 1) + k][j];
    const Moments& total = sky[std::size_t(nt)];

    // Each class must hold at least 4 % of the pixels: a sliver has a near-zero covariance
    // and would win J_t without being a sky (seen on real photos at 1 %).
    const double min_count = 0.04 * total[0];
    int best = -1;
    for (int k = 0; k < nt; ++k) {
        const Moments& ms = sky[std::size_t(k)];
        Moments mg;
        for (int j = 0; j < kMoments; ++j) mg[j] = total[j] - ms[j];
        if (ms[0] < min_count || mg[0] < min_count) continue;
        double cs[9], cg[9];
        covariance(ms, cs);
        covariance(mg, cg);
        const double e = border_energy(cs, cg, s.gamma);
        if (best < 0 || e > out.energy) {
            best = k;
            out.energy = e;
        }
    }
    if (best < 0) {
        // No threshold splits the image: all sky if the largest threshold leaves nearly
        // every column open, else no sky.
        const int* last = &borders[std::size_t(nt - 1) * w];
        double mean = 0.0;
        for (int x = 0; x < w; ++x) mean += last[x];
        mean /= double(w) * h;
        std::fill(out.rows.begin(), out.rows.end(), mean > 0.5 ? h : 0);
        out.threshold = thresholds[std::size_t(nt - 1)];
        return out;
    }
    const int* b = &borders[std::size_t(best) * w];
    // Beyond the paper: the sweep always splits the image, even one without sky. A sky is
    // smooth, so the "sky" side must have a clearly lower mean gradient (un-reset) than the
    // ground side; otherwise there is no sky. Columns stopped in the top 5 % of the frame
    // (by the first edge of a cloud there) are left out while three quarters of the columns
    // remain: their "ground" is mostly sky and says nothing of the ground's texture (the
    // extension walks them down through the cloud later).
    {
        int stopped_high = 0;
        for (int x = 0; x < w; ++x) stopped_high += b[x] < 0.05 * h;
        const bool skip_high = stopped_high > 0 && stopped_high <= w / 4;
        struct G { double sky = 0, ground = 0, ns = 0, ng = 0; };
        std::vector<G> part(static_cast<std::size_t>(blocks));
        imaging::parallel_ranges(blocks, ctx, [&](int b0, int b1) {
            for (int blk = b0; blk < b1; ++blk) {
                G g;
                for (int x = blk * kBlock; x < std::min(w, (blk + 1) * kBlock); ++x) {
                    if (skip_high && b[x] < 0.05 * h) continue;
                    for (int y = 0; y < h; ++y) {
                        const double v = sobel(grey, x, y);
                        if (y < b[x]) { g.sky += v; g.ns += 1; } else { g.ground += v; g.ng += 1; }
                    }
                }
                part[std::size_t(blk)] = g;
            }
        });
        G t;
        for (const G& g : part) { t.sky += g.sky; t.ground += g.ground; t.ns += g.ns; t.ng += g.ng; }
        const double sky_mean = t.sky / std::max(1.0, t.ns), ground_mean = t.ground / std::max(1.0, t.ng);
        out.texture_ratio = ground_mean > 0 ? sky_mean / ground_mean : 1.0;
        // A reflection below a smooth sky (a calm lake under fog, as smooth as the fog) is
        // ground all the same.
        if (out.texture_ratio > s.max_texture_ratio) out.mirror_score = mirror_score(grey, ctx);
        if (out.texture_ratio > s.max_texture_ratio && out.mirror_score < s.min_mirror_score) {
            // No smooth sky above a textured ground: the photo is all sky (clouds split by
            // the sweep) or has none. Sky-coloured pixels decide: blue-dominant, or bright
            // and unsaturated (cloud); 70 % of them means all sky.
            const double sky_like = sky_like_pixels(display);
            out.threshold = thresholds[std::size_t(best)];
            std::fill(out.rows.begin(), out.rows.end(), sky_like > 0.7 * double(w) * h ? h : 0);
            return out;
        }
    }
    out.found = true;
    out.threshold = thresholds[std::size_t(best)];
    // Median filter of the border (odd size; the window is clipped at the image sides).
    const int half = std::max(0, s.median_size / 2);
    std::vector<int> window;
    for (int x = 0; x < w; ++x) {
        window.clear();
        for (int k = std::max(0, x - half); k <= std::min(w - 1, x + half); ++k) window.push_back(b[k]);
        std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
        out.rows[std::size_t(x)] = window[window.size() / 2];
    }
    return out;
}

}  // namespace

SkyBorder find_sky_border(const ImageF& display, const SkySegmentSettings& s,
                          const ExecContext& ctx) {
    SkyBorder out = sweep(display, s, ctx);
    // Beyond the paper: the blue reset lets the sweep through bright hazy ground as well as
    // through white cloud (a hazy plain under a midday sun, a blue-grey farmland seen from a
    // UAV), so that no threshold splits the image or the split's sky is not smooth. Then the
    // sweep is run again without it; its split is taken only if it passes the same tests
    // (two classes of 4 % or more, a sky smoother than the ground) and its sky spans the top
    // of the frame, so a photo of cloud alone stays all sky.
    if (!out.found && s.blue_reset <= 255.0) {
        SkySegmentSettings plain = s;
        plain.blue_reset = 256.0;
        SkyBorder retry = sweep(display, plain, ctx);
        // The retry's sky must span the top of the frame: more than 5 % of the height of sky
        // in 75 % of the columns. A cloud-only photo split by its cloud edges has columns of
        // "ground" from the top (its bright, textured clouds) beside "sky" (a smooth dark
        // cloud); one UAV frame of the dev set (d5_120) fails this and stays all sky.
        int open = 0;
        for (int r : retry.rows) open += r > 0.05 * display.height();
        if (retry.found && open >= 0.75 * double(retry.rows.size())) {
            retry.reset_retried = true;
            return retry;
        }
    }
    return out;
}

}  // namespace sunshift::analysis
