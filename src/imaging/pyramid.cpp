// Burt & Adelson 1983 pyramids: the Laplacian blend of the relit sky and foreground, and
// push-pull hole filling (Gortler et al. 1996).
#include "imaging/pyramid.h"

#include <algorithm>
#include <cmath>

#include <sunshift/render/relight.h>

#include "imaging/filters.h"

namespace sunshift::imaging {
namespace {


}  // namespace

ExpandTaps::ExpandTaps(int n, int m, int factor) : i0(std::size_t(n)), i1(std::size_t(n)), t(std::size_t(n)) {
    for (int i = 0; i < n; ++i) {
        const float f = std::clamp((float(i) + 0.5f) / float(factor) - 0.5f, 0.0f, float(m - 1));
        const int a = std::min(int(f), std::max(0, m - 2));
        i0[std::size_t(i)] = a;
        i1[std::size_t(i)] = std::min(a + 1, m - 1);
        t[std::size_t(i)] = f - float(a);
    }
}

void ensure_size(ImageF& img, int w, int h, int c) {
    if (img.width() != w || img.height() != h || img.channels() != c) img = ImageF::uninitialized(w, h, c);
}

int pyramid_levels(int w, int h) {
    int levels = 1;
    for (int s = std::min(w, h); s >= 16 && levels < 8; s /= 2) ++levels;
    return levels;
}

int blend_levels(int w, int h) { return std::min(4, pyramid_levels(w, h)); }

ImageF pyramid_reduce(const ImageF& in, const ExecContext& ctx) {
    ImageF out, tmp;
    pyramid_reduce(in, out, tmp, ctx);
    return out;
}

void pyramid_reduce(const ImageF& in, ImageF& out, ImageF& tmp, const ExecContext& ctx) {
    const int w = in.width(), h = in.height(), c = in.channels();
    const int ow = (w + 1) / 2, oh = (h + 1) / 2;
    constexpr float k[5] = {1 / 16.f, 4 / 16.f, 6 / 16.f, 4 / 16.f, 1 / 16.f};
    ensure_size(tmp, ow, h, c);
    ensure_size(out, ow, oh, c);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* r = in.row(y);
            float* o = tmp.row(y);
            for (int x = 0; x < ow; ++x) {
                const bool inner = 2 * x - 2 >= 0 && 2 * x + 2 < w;
                for (int ch = 0; ch < c; ++ch) {
                    float acc = 0;
                    if (inner) {
                        const float* p = r + (2 * x - 2) * c + ch;
                        acc = k[0] * p[0] + k[1] * p[c] + k[2] * p[2 * c] + k[3] * p[3 * c] + k[4] * p[4 * c];
                    } else {
                        for (int i = -2; i <= 2; ++i) acc += k[i + 2] * r[std::clamp(2 * x + i, 0, w - 1) * c + ch];
                    }
                    o[x * c + ch] = acc;
                }
            }
        }
    });
    parallel_ranges(oh, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* rows[5];
            for (int i = -2; i <= 2; ++i) rows[i + 2] = tmp.row(std::clamp(2 * y + i, 0, h - 1));
            float* o = out.row(y);
            for (int j = 0; j < ow * c; ++j)
                o[j] = k[0] * rows[0][j] + k[1] * rows[1][j] + k[2] * rows[2][j] + k[3] * rows[3][j] + k[4] * rows[4][j];
        }
    });
}

ImageF pyramid_expand(const ImageF& in, int w, int h, const ExecContext& ctx) {
    const int c = in.channels();
    const ExpandTaps tx(w, in.width()), ty(h, in.height());
    ImageF out = ImageF::uninitialized(w, h, c);
    parallel_ranges(h, ctx, [&](int ya, int yb) {
        for (int y = ya; y < yb; ++y) {
            const float* r0 = in.row(ty.i0[std::size_t(y)]);
            const float* r1 = in.row(ty.i1[std::size_t(y)]);
            const float wy = ty.t[std::size_t(y)];
            float* o = out.row(y);
            for (int x = 0; x < w; ++x) {
                const int x0 = tx.i0[std::size_t(x)] * c, x1 = tx.i1[std::size_t(x)] * c;
                const float wx = tx.t[std::size_t(x)];
                for (int ch = 0; ch < c; ++ch) {
                    const float a = r0[x0 + ch] + wx * (r0[x1 + ch] - r0[x0 + ch]);
                    const float b = r1[x0 + ch] + wx * (r1[x1 + ch] - r1[x0 + ch]);
                    o[x * c + ch] = a + wy * (b - a);
                }
            }
        }
    });
    return out;
}

std::vector<ImageF> gaussian_pyramid(ImageF base, int levels, const ExecContext& ctx) {
    std::vector<ImageF> g;
    g.reserve(std::size_t(levels));
    g.push_back(std::move(base));
    for (int l = 1; l < levels; ++l) g.push_back(pyramid_reduce(g.back(), ctx));
    return g;
}

void gaussian_pyramid(std::vector<ImageF>& g, int levels, ImageF& tmp, const ExecContext& ctx) {
    g.resize(std::size_t(levels));
    for (int l = 1; l < levels; ++l) pyramid_reduce(g[std::size_t(l) - 1], g[std::size_t(l)], tmp, ctx);
}

ImageF collapse_blend(const std::vector<ImageF>& gd, const std::vector<ImageF>& gm, const ImageF& b,
                      const ExecContext& ctx) {
    std::vector<ImageF> work;
    collapse_blend(gd, gm, b, work, ctx);
    return std::move(work[0]);
}

void collapse_blend(const std::vector<ImageF>& gd, const std::vector<ImageF>& gm, const ImageF& b,
                    std::vector<ImageF>& work, const ExecContext& ctx) {
    const int levels = int(gd.size());
    const int c = gd[0].channels();
    work.resize(std::size_t(levels));
    // Top: the coarsest Gaussian level is its own Laplacian band.
    ImageF& top = work.back();
    ensure_size(top, gd.back().width(), gd.back().height(), c);
    {
        ImageF& out = top;
        const ImageF& x = gd.back();
        // With one level this is the base: out = b + m d, in the same pass.
        const ImageF& m = gm[std::size_t(levels) - 1];
        const bool base = levels == 1;
        parallel_ranges(x.height(), ctx, [&](int ya, int yb) {
            for (int y = ya; y < yb; ++y) {
                const float* px = x.row(y);
                const float* pm = m.row(y);
                float* o = out.row(y);
                for (int i = 0; i < x.width(); ++i)
                    for (int ch = 0; ch < c; ++ch) o[i * c + ch] = pm[i] * px[i * c + ch];
                if (base) {
                    const float* pb = b.row(y);
                    for (int i = 0; i < x.width() * c; ++i) o[i] += pb[i];
                }
            }
        });
    }
    // Down the pyramid: out_l = m_l (G_l - EXPAND G_l+1) + EXPAND out_l+1 (+ b at level 0),
    // both expansions sharing one set of bilinear taps.
    for (int l = levels - 2; l >= 0; --l) {
        const ImageF& x = gd[std::size_t(l)];
        const ImageF& coarse = gd[std::size_t(l) + 1];
        const ImageF& m = gm[std::size_t(l)];
        const int lw = x.width(), lh = x.height();
        const ExpandTaps tx(lw, coarse.width()), ty(lh, coarse.height());
        const ImageF& out = work[std::size_t(l) + 1];
        ImageF& next = work[std::size_t(l)];
        ensure_size(next, lw, lh, c);
        parallel_ranges(lh, ctx, [&](int ya, int yb) {
            for (int y = ya; y < yb; ++y) {
                const int j0 = ty.i0[std::size_t(y)], j1 = ty.i1[std::size_t(y)];
                const float wy = ty.t[std::size_t(y)];
                const float *g0 = coarse.row(j0), *g1 = coarse.row(j1);
                const float *o0 = out.row(j0), *o1 = out.row(j1);
                const float* px = x.row(y);
                const float* pm = m.row(y);
                const float* pb = l == 0 ? b.row(y) : nullptr;
                float* o = next.row(y);
                for (int i = 0; i < lw; ++i) {
                    const int a0 = tx.i0[std::size_t(i)] * c, a1 = tx.i1[std::size_t(i)] * c;
                    const float wx = tx.t[std::size_t(i)];
                    const float t = pm[i];
                    for (int ch = 0; ch < c; ++ch) {
                        const float ga = g0[a0 + ch] + wx * (g0[a1 + ch] - g0[a0 + ch]);
                        const float gb = g1[a0 + ch] + wx * (g1[a1 + ch] - g1[a0 + ch]);
                        const float oa = o0[a0 + ch] + wx * (o0[a1 + ch] - o0[a0 + ch]);
                        const float ob = o1[a0 + ch] + wx * (o1[a1 + ch] - o1[a0 + ch]);
                        const float eg = ga + wy * (gb - ga), eo = oa + wy * (ob - oa);
                        float v = t * (px[i * c + ch] - eg) + eo;
                        if (pb) v += pb[i * c + ch];
                        o[i * c + ch] = v;
                    }
                }
            }
        });
    }
}

ImageF laplacian_blend(const ImageF& a, const ImageF& b, const ImageF& mask, const ExecContext& ctx) {
    // The pyramids are linear, so blending the bands of a and b with the mask's Gaussian
    // weights m_l equals b + the same blend of d = a - b against zero:
    //   out = b + collapse(m_l L_l(d)),  L_l = G_l - EXPAND(G_l+1).
    // One image pyramid instead of two.
    const int w = a.width(), h = a.height(), c = a.channels();
    const int levels = pyramid_levels(w, h);
    ImageF d = ImageF::uninitialized(w, h, c);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* pa = a.row(y);
            const float* pb = b.row(y);
            float* o = d.row(y);
            for (int i = 0; i < w * c; ++i) o[i] = pa[i] - pb[i];
        }
    });
    const std::vector<ImageF> gd = gaussian_pyramid(std::move(d), levels, ctx);
    const std::vector<ImageF> gm = gaussian_pyramid(mask, levels, ctx);
    return collapse_blend(gd, gm, b, ctx);
}

ImageF push_pull_fill(const ImageF& rgb, const ImageF& hole, const ExecContext& ctx) {
    // Push-pull (Gortler et al. 1996): average the known pixels (weight 1 - hole) down a
    // pyramid, then fill each level's unknown part from the coarser level on the way up.
    const int c = rgb.channels();
    std::vector<ImageF> num, den;
    {
        ImageF n = ImageF::uninitialized(rgb.width(), rgb.height(), c);
        ImageF d = ImageF::uninitialized(rgb.width(), rgb.height(), 1);
        parallel_ranges(rgb.height(), ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < rgb.width(); ++x) {
                    const float wgt = 1.0f - std::clamp(hole.at(x, y, 0), 0.0f, 1.0f);
                    d.at(x, y, 0) = wgt;
                    for (int k = 0; k < c; ++k) n.at(x, y, k) = wgt * rgb.at(x, y, k);
                }
        });
        num.push_back(std::move(n));
        den.push_back(std::move(d));
    }
    while (std::min(num.back().width(), num.back().height()) > 2) {
        num.push_back(pyramid_reduce(num.back(), ctx));
        den.push_back(pyramid_reduce(den.back(), ctx));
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
        const ImageF up = pyramid_expand(filled, n.width(), n.height(), ctx);
        ImageF next = ImageF::uninitialized(n.width(), n.height(), c);
        parallel_ranges(n.height(), ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < n.width(); ++x) {
                    // Known weight w in [0, 1]: w of the level's own average, 1 - w of the
                    // coarser fill.
                    const float dw = std::min(1.0f, d.at(x, y, 0));
                    for (int k = 0; k < c; ++k) {
                        const float own = d.at(x, y, 0) > 1e-6f ? n.at(x, y, k) / d.at(x, y, 0) : 0.0f;
                        next.at(x, y, k) = dw * own + (1.0f - dw) * up.at(x, y, k);
                    }
                }
        });
        filled = std::move(next);
    }
    return filled;
}

}  // namespace sunshift::imaging
