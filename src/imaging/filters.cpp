// Shared image operations (see filters.h).
#include "imaging/filters.h"
#include "imaging/pyramid.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <sunshift/core/parallel.h>

namespace sunshift::imaging {

void parallel_ranges(int n, const ExecContext& ctx, FunctionRef<void(int, int)> fn) {
    if (n <= 0) return;
    // Tiles of a 1-wide domain are runs of rows; the cut only decides who computes what.
    parallel_tiles(TileGrid(Roi{0, 0, 1, n}, n < 64 ? 1 : 32), ctx,
                   [&](const Tile& t) { fn(t.roi.y0, t.roi.y1); });
}

namespace {

// Horizontal running-sum box of one row, window clipped to [0, w).
void box_row(const float* in, float* out, int w, int r) {
    double sum = 0.0;
    const int first = std::min(r, w - 1);
    for (int x = 0; x <= first; ++x) sum += in[x];
    for (int x = 0; x < w; ++x) {
        const int lo = std::max(0, x - r), hi = std::min(w - 1, x + r);
        out[x] = float(sum / double(hi - lo + 1));
        if (x + r + 1 < w) sum += in[x + r + 1];
        if (x - r >= 0) sum -= in[x - r];
    }
}

}  // namespace

ImageF box_filter(const ImageF& src, int radius, const ExecContext& ctx) {
    if (radius <= 0 || src.empty()) return src;
    ImageF tmp, out;
    box_filter(src, radius, ctx, tmp, out);
    return out;
}

void box_filter(const ImageF& src, int radius, const ExecContext& ctx, ImageF& tmp, ImageF& out) {
    const int w = src.width(), h = src.height();
    if (radius <= 0 || src.empty()) {
        out = src;
        return;
    }
    ensure_size(tmp, w, h, 1);
    ensure_size(out, w, h, 1);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) box_row(src.row(y), tmp.row(y), w, radius);
    });
    // Vertical pass over blocks of columns, walking down the rows (cache-friendly).
    constexpr int kBlock = 64;
    const int blocks = (w + kBlock - 1) / kBlock;
    parallel_ranges(blocks, ctx, [&](int b0, int b1) {
        std::vector<double> sum(kBlock);
        for (int b = b0; b < b1; ++b) {
            const int x0 = b * kBlock, x1 = std::min(w, x0 + kBlock), n = x1 - x0;
            std::fill(sum.begin(), sum.end(), 0.0);
            const int first = std::min(radius, h - 1);
            for (int y = 0; y <= first; ++y)
                for (int i = 0; i < n; ++i) sum[i] += tmp.row(y)[x0 + i];
            for (int y = 0; y < h; ++y) {
                const int lo = std::max(0, y - radius), hi = std::min(h - 1, y + radius);
                const double inv = 1.0 / double(hi - lo + 1);
                float* o = out.row(y) + x0;
                for (int i = 0; i < n; ++i) o[i] = float(sum[i] * inv);
                if (y + radius + 1 < h) {
                    const float* add = tmp.row(y + radius + 1) + x0;
                    for (int i = 0; i < n; ++i) sum[i] += add[i];
                }
                if (y - radius >= 0) {
                    const float* sub = tmp.row(y - radius) + x0;
                    for (int i = 0; i < n; ++i) sum[i] -= sub[i];
                }
            }
        }
    });
}

ImageF gaussian_blur(const ImageF& src, double sigma, const ExecContext& ctx) {
    if (sigma <= 0.0) return src;
    // Three boxes of width w = 2r + 1 have variance 3 (w^2 - 1) / 12 = sigma^2.
    const int r = std::max(1, int(std::lround((std::sqrt(4.0 * sigma * sigma + 1.0) - 1.0) / 2.0)));
    ImageF a = box_filter(src, r, ctx);
    ImageF b = box_filter(a, r, ctx);
    return box_filter(b, r, ctx);
}

namespace {

// The guided filter's linear coefficients, box-averaged: q = ma * I + mb (He et al. 2010,
// a = cov(I, p) / (var(I) + eps), b = mean(p) - a mean(I)).
void guided_coefficients(const ImageF& guide, const ImageF& src, int radius, double eps,
                         const ExecContext& ctx, ImageF& ma, ImageF& mb) {
    const int w = src.width(), h = src.height();
    ImageF ip(w, h, 1), ii(w, h, 1);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const float g = guide.row(y)[x], p = src.row(y)[x];
                ip.row(y)[x] = g * p;
                ii.row(y)[x] = g * g;
            }
    });
    const ImageF mi = box_filter(guide, radius, ctx), mp = box_filter(src, radius, ctx);
    const ImageF mip = box_filter(ip, radius, ctx), mii = box_filter(ii, radius, ctx);
    ImageF a(w, h, 1), b(w, h, 1);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const double m_i = mi.row(y)[x], m_p = mp.row(y)[x];
                const double cov = mip.row(y)[x] - m_i * m_p;
                const double var = mii.row(y)[x] - m_i * m_i;
                const double av = cov / (var + eps);
                a.row(y)[x] = float(av);
                b.row(y)[x] = float(m_p - av * m_i);
            }
    });
    ma = box_filter(a, radius, ctx);
    mb = box_filter(b, radius, ctx);
}

}  // namespace

ImageF guided_filter(const ImageF& guide, const ImageF& src, int radius, double eps,
                     const ExecContext& ctx) {
    const int w = src.width(), h = src.height();
    if (radius <= 0) return src;
    ImageF ma, mb;
    guided_coefficients(guide, src, radius, eps, ctx, ma, mb);
    ImageF out(w, h, 1);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x)
                out.row(y)[x] = ma.row(y)[x] * guide.row(y)[x] + mb.row(y)[x];
    });
    return out;
}

ImageF downsample(const ImageF& src, int f, const ExecContext& ctx) {
    if (f <= 1) return src;
    const int w = src.width(), h = src.height(), c = src.channels();
    const int sw = (w + f - 1) / f, sh = (h + f - 1) / f;
    ImageF out(sw, sh, c);
    parallel_ranges(sh, ctx, [&](int y0, int y1) {
        std::vector<double> acc(std::size_t(sw) * c);
        for (int y = y0; y < y1; ++y) {
            std::fill(acc.begin(), acc.end(), 0.0);
            const int ya = y * f, yb = std::min(h, ya + f);
            for (int yy = ya; yy < yb; ++yy) {
                const float* in = src.row(yy);
                for (int x = 0; x < w; ++x)
                    for (int k = 0; k < c; ++k) acc[std::size_t(x / f) * c + k] += in[x * c + k];
            }
            float* o = out.row(y);
            for (int x = 0; x < sw; ++x) {
                const int n = (std::min(w, (x + 1) * f) - x * f) * (yb - ya);
                for (int k = 0; k < c; ++k) o[x * c + k] = float(acc[std::size_t(x) * c + k] / n);
            }
        }
    });
    return out;
}

namespace {

// Bilinear source coordinates of each output column (pixel-centre aligned), the same for
// every row: the two source columns and the weight of the second.
struct UpsampleColumns {
    std::vector<int> xa, xb;
    std::vector<float> tx;
};

UpsampleColumns upsample_columns(int sw, int w) {
    UpsampleColumns c;
    c.xa.resize(std::size_t(w));
    c.xb.resize(std::size_t(w));
    c.tx.resize(std::size_t(w));
    const double sx = double(sw) / w;
    for (int x = 0; x < w; ++x) {
        const double fx = std::clamp((x + 0.5) * sx - 0.5, 0.0, double(sw - 1));
        const int xa = std::min(int(fx), std::max(0, sw - 2));
        c.xa[std::size_t(x)] = xa;
        c.xb[std::size_t(x)] = std::min(xa + 1, sw - 1);
        c.tx[std::size_t(x)] = float(fx - xa);
    }
    return c;
}

// Row y of the bilinear upsampling: the two source rows and the weight of the second.
inline void upsample_row(int y, int sh, double sy, int& ya, int& yb, float& ty) {
    const double fy = std::clamp((y + 0.5) * sy - 0.5, 0.0, double(sh - 1));
    ya = std::min(int(fy), std::max(0, sh - 2));
    yb = std::min(ya + 1, sh - 1);
    ty = float(fy - ya);
}

}  // namespace

ImageF upsample(const ImageF& src, int w, int h, const ExecContext& ctx) {
    const int sw = src.width(), sh = src.height(), c = src.channels();
    ImageF out(w, h, c);
    const double sy = double(sh) / h;
    const UpsampleColumns cols = upsample_columns(sw, w);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            int ya, yb;
            float ty;
            upsample_row(y, sh, sy, ya, yb, ty);
            const float* ra = src.row(ya);
            const float* rb = src.row(yb);
            float* o = out.row(y);
            for (int x = 0; x < w; ++x) {
                const int xa = cols.xa[std::size_t(x)], xb = cols.xb[std::size_t(x)];
                const float tx = cols.tx[std::size_t(x)];
                for (int k = 0; k < c; ++k) {
                    const float top = ra[xa * c + k] + tx * (ra[xb * c + k] - ra[xa * c + k]);
                    const float bot = rb[xa * c + k] + tx * (rb[xb * c + k] - rb[xa * c + k]);
                    o[x * c + k] = top + ty * (bot - top);
                }
            }
        }
    });
    return out;
}

ImageF fast_guided_filter(const ImageF& guide, const ImageF& src, int radius, double eps,
                          int factor, const ExecContext& ctx) {
    if (factor <= 1) return guided_filter(guide, src, radius, eps, ctx);
    const int w = src.width(), h = src.height();
    const ImageF gi = downsample(guide, factor, ctx), pi = downsample(src, factor, ctx);
    ImageF ma, mb;
    guided_coefficients(gi, pi, std::max(1, radius / factor), eps, ctx, ma, mb);
    // Bring a and b up bilinearly and apply them at full resolution in one pass (the same
    // arithmetic as upsample(), without the full-size coefficient images).
    const int sw = ma.width(), sh = ma.height();
    const double sy = double(sh) / h;
    const UpsampleColumns cols = upsample_columns(sw, w);
    ImageF out(w, h, 1);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            int ya, yb;
            float ty;
            upsample_row(y, sh, sy, ya, yb, ty);
            const float *aa = ma.row(ya), *ab = ma.row(yb), *ba = mb.row(ya), *bb = mb.row(yb);
            const float* g = guide.row(y);
            float* o = out.row(y);
            for (int x = 0; x < w; ++x) {
                const int xa = cols.xa[std::size_t(x)], xb = cols.xb[std::size_t(x)];
                const float tx = cols.tx[std::size_t(x)];
                const float at = aa[xa] + tx * (aa[xb] - aa[xa]), abt = ab[xa] + tx * (ab[xb] - ab[xa]);
                const float bt = ba[xa] + tx * (ba[xb] - ba[xa]), bbt = bb[xa] + tx * (bb[xb] - bb[xa]);
                o[x] = (at + ty * (abt - at)) * g[x] + (bt + ty * (bbt - bt));
            }
        }
    });
    return out;
}

ImageF min_filter(const ImageF& src, int radius, const ExecContext& ctx) {
    const int w = src.width(), h = src.height();
    if (radius <= 0) return src;
    ImageF tmp(w, h, 1), out(w, h, 1);
    // Straightforward O(r) per pixel per pass: radii here are a few pixels at working size.
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* in = src.row(y);
            float* o = tmp.row(y);
            for (int x = 0; x < w; ++x) {
                float m = in[x];
                const int lo = std::max(0, x - radius), hi = std::min(w - 1, x + radius);
                for (int k = lo; k <= hi; ++k) m = std::min(m, in[k]);
                o[x] = m;
            }
        }
    });
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* o = out.row(y);
            std::copy(tmp.row(y), tmp.row(y) + w, o);
            const int lo = std::max(0, y - radius), hi = std::min(h - 1, y + radius);
            for (int k = lo; k <= hi; ++k) {
                const float* in = tmp.row(k);
                for (int x = 0; x < w; ++x) o[x] = std::min(o[x], in[x]);
            }
        }
    });
    return out;
}

ImageF grey_of(const ImageF& rgb, const ExecContext& ctx) {
    const int w = rgb.width(), h = rgb.height();
    ImageF out(w, h, 1);
    parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* p = rgb.row(y);
            float* o = out.row(y);
            for (int x = 0; x < w; ++x)
                o[x] = 0.299f * p[3 * x] + 0.587f * p[3 * x + 1] + 0.114f * p[3 * x + 2];
        }
    });
    return out;
}

}  // namespace sunshift::imaging
