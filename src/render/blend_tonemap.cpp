// Laplacian blending (Burt & Adelson 1983), Reinhard 2001 colour transfer, Reinhard 2002
// tone mapping.
#include <sunshift/render/relight.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

#include "analysis/filters.h"

namespace sunshift::render {
namespace {

// REDUCE: 5-tap binomial [1 4 6 4 1] / 16 blur, then every other pixel (borders clamped).
ImageF reduce(const ImageF& in, const ExecContext& ctx) {
    const int w = in.width(), h = in.height(), c = in.channels();
    const int ow = (w + 1) / 2, oh = (h + 1) / 2;
    constexpr float k[5] = {1 / 16.f, 4 / 16.f, 6 / 16.f, 4 / 16.f, 1 / 16.f};
    ImageF tmp(ow, h, c), out(ow, oh, c);
    analysis::detail::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* r = in.row(y);
            float* o = tmp.row(y);
            for (int x = 0; x < ow; ++x)
                for (int ch = 0; ch < c; ++ch) {
                    float acc = 0;
                    for (int i = -2; i <= 2; ++i) acc += k[i + 2] * r[std::clamp(2 * x + i, 0, w - 1) * c + ch];
                    o[x * c + ch] = acc;
                }
        }
    });
    analysis::detail::parallel_ranges(oh, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* rows[5];
            for (int i = -2; i <= 2; ++i) rows[i + 2] = tmp.row(std::clamp(2 * y + i, 0, h - 1));
            float* o = out.row(y);
            for (int j = 0; j < ow * c; ++j)
                o[j] = k[0] * rows[0][j] + k[1] * rows[1][j] + k[2] * rows[2][j] + k[3] * rows[3][j] + k[4] * rows[4][j];
        }
    });
    return out;
}

// EXPAND to (w, h): bilinear interpolation of the coarse level (pixel centres of level l+1
// sit at 2x + 0.5 of level l).
ImageF expand(const ImageF& in, int w, int h, const ExecContext& ctx) {
    const int iw = in.width(), ih = in.height(), c = in.channels();
    ImageF out(w, h, c);
    analysis::detail::parallel_ranges(h, ctx, [&](int ya, int yb) {
        for (int y = ya; y < yb; ++y) {
            const float fy = std::clamp((y + 0.5f) * 0.5f - 0.5f, 0.0f, float(ih - 1));
            const int y0 = std::min(int(fy), std::max(0, ih - 2)), y1 = std::min(y0 + 1, ih - 1);
            const float ty = fy - y0;
            const float* r0 = in.row(y0);
            const float* r1 = in.row(y1);
            float* o = out.row(y);
            for (int x = 0; x < w; ++x) {
                const float fx = std::clamp((x + 0.5f) * 0.5f - 0.5f, 0.0f, float(iw - 1));
                const int x0 = std::min(int(fx), std::max(0, iw - 2)), x1 = std::min(x0 + 1, iw - 1);
                const float tx = fx - x0;
                for (int ch = 0; ch < c; ++ch) {
                    const float a = r0[x0 * c + ch] + tx * (r0[x1 * c + ch] - r0[x0 * c + ch]);
                    const float b = r1[x0 * c + ch] + tx * (r1[x1 * c + ch] - r1[x0 * c + ch]);
                    o[x * c + ch] = a + ty * (b - a);
                }
            }
        }
    });
    return out;
}

}  // namespace

ImageF laplacian_blend(const ImageF& a, const ImageF& b, const ImageF& mask, const ExecContext& ctx) {
    // The pyramids are linear, so blending the bands of a and b with the mask's Gaussian
    // weights m_l equals b + the same blend of d = a - b against zero:
    //   out = b + collapse(m_l L_l(d)),  L_l = G_l - EXPAND(G_l+1).
    // One image pyramid instead of two.
    const int w = a.width(), h = a.height(), c = a.channels();
    int levels = 1;
    for (int s = std::min(w, h); s >= 16 && levels < 8; s /= 2) ++levels;
    ImageF d(w, h, c);
    analysis::detail::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* pa = a.row(y);
            const float* pb = b.row(y);
            float* o = d.row(y);
            for (int i = 0; i < w * c; ++i) o[i] = pa[i] - pb[i];
        }
    });
    std::vector<ImageF> gd, gm;
    gd.push_back(std::move(d));
    gm.push_back(mask);
    for (int l = 1; l < levels; ++l) {
        gd.push_back(reduce(gd.back(), ctx));
        gm.push_back(reduce(gm.back(), ctx));
    }
    ImageF out;
    for (int l = levels - 1; l >= 0; --l) {
        const ImageF& x = gd[std::size_t(l)];
        const ImageF& m = gm[std::size_t(l)];
        const int lw = x.width(), lh = x.height();
        const bool top = l == levels - 1;
        ImageF ex, eo;
        if (!top) {
            ex = expand(gd[std::size_t(l) + 1], lw, lh, ctx);
            eo = expand(out, lw, lh, ctx);
        }
        ImageF band(lw, lh, c);
        analysis::detail::parallel_ranges(lh, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* px = x.row(y);
                const float* pm = m.row(y);
                const float* pe = top ? nullptr : ex.row(y);
                const float* po = top ? nullptr : eo.row(y);
                const float* pb = l == 0 ? b.row(y) : nullptr;
                float* o = band.row(y);
                for (int xx = 0; xx < lw; ++xx) {
                    const float t = pm[xx];
                    for (int ch = 0; ch < c; ++ch) {
                        const int i = xx * c + ch;
                        float v = top ? t * px[i] : t * (px[i] - pe[i]) + po[i];
                        if (pb) v += pb[i];
                        o[i] = v;
                    }
                }
            }
        });
        out = std::move(band);
    }
    return out;
}

ImageF push_pull_fill(const ImageF& rgb, const ImageF& hole, const ExecContext& ctx) {
    // Push-pull (Gortler et al. 1996): average the known pixels (weight 1 - hole) down a
    // pyramid, then fill each level's unknown part from the coarser level on the way up.
    const int c = rgb.channels();
    std::vector<ImageF> num, den;
    {
        ImageF n(rgb.width(), rgb.height(), c), d(rgb.width(), rgb.height(), 1);
        for (int y = 0; y < rgb.height(); ++y)
            for (int x = 0; x < rgb.width(); ++x) {
                const float wgt = 1.0f - std::clamp(hole.at(x, y, 0), 0.0f, 1.0f);
                d.at(x, y, 0) = wgt;
                for (int k = 0; k < c; ++k) n.at(x, y, k) = wgt * rgb.at(x, y, k);
            }
        num.push_back(std::move(n));
        den.push_back(std::move(d));
    }
    while (std::min(num.back().width(), num.back().height()) > 2) {
        num.push_back(reduce(num.back(), ctx));
        den.push_back(reduce(den.back(), ctx));
    }
    // Coarsest: normalised average (a fully unknown level stays 0).
    const int top = int(num.size()) - 1;
    ImageF filled(num[std::size_t(top)].width(), num[std::size_t(top)].height(), c);
    for (int y = 0; y < filled.height(); ++y)
        for (int x = 0; x < filled.width(); ++x) {
            const float d = den[std::size_t(top)].at(x, y, 0);
            for (int k = 0; k < c; ++k) filled.at(x, y, k) = d > 1e-6f ? num[std::size_t(top)].at(x, y, k) / d : 0.0f;
        }
    for (int l = top - 1; l >= 0; --l) {
        const ImageF& n = num[std::size_t(l)];
        const ImageF& d = den[std::size_t(l)];
        const ImageF up = expand(filled, n.width(), n.height(), ctx);
        ImageF next(n.width(), n.height(), c);
        for (int y = 0; y < n.height(); ++y)
            for (int x = 0; x < n.width(); ++x) {
                // Known weight w in [0, 1]: w of the level's own average, 1 - w of the coarser fill.
                const float dw = std::min(1.0f, d.at(x, y, 0));
                for (int k = 0; k < c; ++k) {
                    const float own = d.at(x, y, 0) > 1e-6f ? n.at(x, y, k) / d.at(x, y, 0) : 0.0f;
                    next.at(x, y, k) = dw * own + (1.0f - dw) * up.at(x, y, k);
                }
            }
        filled = std::move(next);
    }
    return filled;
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

void lab_statistics(const ImageF& rgb, const ImageF& alpha, const ExecContext& ctx, double mean[3],
                    double stdev[3]) {
    using Sums = std::array<double, 7>;
    const Sums s = deterministic_reduce(
        rgb.roi(), ctx, Sums{},
        [&](const Roi& r) {
            Sums p{};
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x) {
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

void tonemap_reinhard(ImageF& rgb, double k, double white, const ExecContext& ctx) {
    const double w2 = white * white;
    parallel_tiles(rgb.roi(), ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y)
            for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                float* p = rgb.pixel(x, y);
                const double lw = luminance(p);
                if (lw <= 0.0) continue;
                const double l = k * lw;
                const double ld = l * (1.0 + l / w2) / (1.0 + l);
                const double g = ld / lw;
                for (int c = 0; c < 3; ++c) p[c] = float(std::min(1.0, p[c] * g));
            }
    });
}

}  // namespace sunshift::render
