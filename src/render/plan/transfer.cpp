// Sky statistics and the Reinhard et al. 2001 colour transfer (paper 6.1).
#include <algorithm>
#include <cmath>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>
#include <sunshift/render/relight.h>

#include "render/plan/plan.h"

namespace sunshift::render {

std::array<double, 4> weighted_mean_rgb(const ImageF& rgb, const ImageF& w, const ExecContext& ctx) {
    using S = std::array<double, 4>;
    return deterministic_reduce(
        rgb.roi(), ctx, S{},
        [&](const Roi& r) {
            S p{};
            for (int y = r.y0; y < r.y1; ++y) {
                const float* c = rgb.row(y) + r.x0 * 3;
                const float* a = w.empty() ? nullptr : w.row(y) + r.x0;
                // Per-row float partials (at most 64 terms) folded into the double tile sums.
                float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
                for (int x = 0; x < r.x1 - r.x0; ++x) {
                    const float wt = a ? a[x] : 1.0f;
                    s0 += wt * c[3 * x];
                    s1 += wt * c[3 * x + 1];
                    s2 += wt * c[3 * x + 2];
                    s3 += wt;
                }
                p[0] += s0;
                p[1] += s1;
                p[2] += s2;
                p[3] += s3;
            }
            return p;
        },
        [](S a, const S& b) {
            for (int i = 0; i < 4; ++i) a[std::size_t(i)] += b[std::size_t(i)];
            return a;
        });
}

void LabTransfer::apply(const float in[3], float out[3]) const {
    const double rgb[3] = {in[0], in[1], in[2]};
    double lab[3], res[3];
    rgb_to_lab(rgb, lab);
    for (int i = 0; i < 3; ++i)
        lab[i] = (lab[i] - src_mean[i]) * (src_std[i] > 1e-9 ? tgt_std[i] / src_std[i] : 1.0) + tgt_mean[i];
    lab_to_rgb(lab, res);
    for (int i = 0; i < 3; ++i) out[i] = float(std::max(0.0, res[i]));
}

LabTransfer LabTransfer::shifted(const double mean[3]) const {
    LabTransfer g = *this;
    for (int i = 0; i < 3; ++i) {
        g.src_mean[i] = mean[i];
        g.tgt_mean[i] = tgt_mean[i] + (mean[i] - src_mean[i]);
    }
    return g;
}

void lab_statistics(const ImageF& rgb, const ImageF& alpha, const ExecContext& ctx, double mean[3],
                    double stdev[3], int step) {
    using Sums = std::array<double, 7>;
    step = std::max(1, step);
    // The first multiple of `step` at or after v: samples on a global lattice, whatever the tiles.
    const auto first = [step](int v) { return (v + step - 1) / step * step; };
    const Sums s = deterministic_reduce(
        rgb.roi(), ctx, Sums{},
        [&](const Roi& r) {
            Sums p{};
            for (int y = first(r.y0); y < r.y1; y += step)
                for (int x = first(r.x0); x < r.x1; x += step) {
                    const double a = alpha.at(x, y, 0);
                    if (a <= 0.0) continue;
                    const float* px = rgb.pixel(x, y);
                    const double c[3] = {px[0], px[1], px[2]};
                    double lab[3];
                    rgb_to_lab(c, lab);
                    p[0] += a;
                    for (int i = 0; i < 3; ++i) {
                        p[1 + std::size_t(i)] += a * lab[i];
                        p[4 + std::size_t(i)] += a * lab[i] * lab[i];
                    }
                }
            return p;
        },
        [](Sums x, const Sums& y) {
            for (std::size_t i = 0; i < x.size(); ++i) x[i] += y[i];
            return x;
        });
    for (int i = 0; i < 3; ++i) {
        mean[i] = s[0] > 0 ? s[1 + std::size_t(i)] / s[0] : 0.0;
        stdev[i] = s[0] > 0 ? std::sqrt(std::max(0.0, s[4 + std::size_t(i)] / s[0] - mean[i] * mean[i])) : 0.0;
    }
}

CoarseGrid transfer_grid(const ImageF& small, const LabTransfer& f, int w, int h, const ExecContext& ctx) {
    CoarseGrid g;
    g.shift = CoarseGrid::shift_for(w, h);
    g.step = 1 << g.shift;
    const int step = g.step, factor = RelightPlan::Data::kSmallFactor;
    g.gw = (w + step - 1) / step + 1;
    g.gh = (h + step - 1) / step + 1;
    g.values = ImageF(g.gw, g.gh, 3);
    // Node (i, j) sits at frame pixel (i step, j step), i.e. at ((i step + 0.5) / factor - 0.5,
    // ...) of the small render (bilinear there).
    const auto fetch = [&](double fx, double fy, float out[3]) {
        fx = std::clamp(fx, 0.0, double(small.width() - 1));
        fy = std::clamp(fy, 0.0, double(small.height() - 1));
        const int x0 = std::min(int(fx), std::max(0, small.width() - 2)), y0 = std::min(int(fy), std::max(0, small.height() - 2));
        const int x1 = std::min(x0 + 1, small.width() - 1), y1 = std::min(y0 + 1, small.height() - 1);
        const float tx = float(fx - x0), ty = float(fy - y0);
        for (int c = 0; c < 3; ++c) {
            const float top = small.at(x0, y0, c) + tx * (small.at(x1, y0, c) - small.at(x0, y0, c));
            const float bot = small.at(x0, y1, c) + tx * (small.at(x1, y1, c) - small.at(x0, y1, c));
            out[c] = top + ty * (bot - top);
        }
    };
    parallel_tiles(Roi{0, 0, g.gw, g.gh}, ctx, [&](const Tile& tile) {
        for (int j = tile.roi.y0; j < tile.roi.y1; ++j)
            for (int i = tile.roi.x0; i < tile.roi.x1; ++i) {
                const double px = (std::min(w - 1, i * step) + 0.5) / factor - 0.5;
                const double py = (std::min(h - 1, j * step) + 0.5) / factor - 0.5;
                float c[3];
                fetch(px, py, c);
                f.apply(c, g.values.pixel(i, j));
            }
    });
    return g;
}

}  // namespace sunshift::render
