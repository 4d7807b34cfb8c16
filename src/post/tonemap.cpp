// Reinhard et al. 2002 photographic tone reproduction: the global operator and the local
// dodging-and-burning one (include/sunshift/post/tonemap.h).
#include <sunshift/post/tonemap.h>

#include <algorithm>
#include <cmath>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

#include "imaging/filters.h"

namespace sunshift::post {

void tonemap_reinhard(ImageF& rgb, double k, double white, const ExecContext& ctx) {
    // Ld = L (1 + L / Lwhite^2) / (1 + L) on the scaled luminance L = k Lw; colour ratios kept.
    const float w2 = float(white * white), kf = float(k);
    imaging::parallel_ranges(rgb.height(), ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* p = rgb.row(y);
            for (int x = 0; x < rgb.width(); ++x, p += 3) {
                const float lw = luminance(p);
                if (!(lw > 0.0f)) continue;
                const float l = kf * lw;
                const float g = kf * (1.0f + l / w2) / (1.0f + l);  // Ld / Lw
                for (int c = 0; c < 3; ++c) p[c] = std::min(1.0f, p[c] * g);
            }
        }
    });
}

void tonemap_reinhard_local(ImageF& rgb, double k, double white, const ExecContext& ctx) {
    // Reinhard 2002 section 3 (dodging and burning). Centre-surround function at scale s:
    //     V(s) = (V1(s) - V2(s)) / (2^phi a / s^2 + V1(s)),
    // V1 the luminance blurred by a Gaussian of sigma_s, V2 by one 1.6 times wider (so V2 at
    // scale i is V1 at scale i + 1). Per pixel the largest scale whose |V| stays under eps
    // (scanning up from the smallest) gives the local adaptation V1, and
    //     Ld = L (1 + V1 / Lwhite^2) / (1 + V1):
    // a pixel brighter than its surround is darkened less (dodging), a darker one more
    // (burning); V1 = L is the global operator. Reinhard's constants: phi = 8, eps = 0.05,
    // a = 0.18; s = 4 sigma (his R_i of width alpha_1 s, alpha_1 = 1 / (2 sqrt 2)). Scales:
    // sigma = 1.6^(i+1) px, i = 0..7, times max(1, long side / 1024) so a bigger image sees
    // the same neighbourhoods (from 1.6 px: gaussian_blur's three boxes cannot make a
    // narrower Gaussian, and two scales of one box width would always look uniform).
    const int w = rgb.width(), h = rgb.height();
    if (w == 0 || h == 0) return;
    constexpr int kScales = 8;
    constexpr double kPhi = 8.0, kEps = 0.05, kKey = 0.18;
    const double size_scale = std::max(1.0, std::max(w, h) / 1024.0);
    ImageF lum(w, h, 1);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) lum.row(y)[x] = float(k) * std::max(0.0f, luminance(rgb.pixel(x, y)));
    });
    ImageF adapt(w, h, 1), done(w, h, 1, 0.0f);
    ImageF v1 = imaging::gaussian_blur(lum, 1.6 * size_scale, ctx);
    // Where even the smallest scale is not uniform (next to an edge) the adaptation is the
    // pixel itself (Reinhard's smallest kernel is below a pixel wide): the global operator,
    // so no dark or bright halo along edges.
    adapt = lum;
    for (int i = 0; i < kScales; ++i) {
        const double sigma = size_scale * std::pow(1.6, i + 1);
        const double s = 4.0 * sigma;
        const float floor_term = float(std::exp2(kPhi) * kKey / (s * s));
        ImageF v2 = imaging::gaussian_blur(lum, 1.6 * sigma, ctx);
        imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x) {
                    float& d = done.row(y)[x];
                    if (d != 0.0f) continue;
                    const float a = v1.row(y)[x], b = v2.row(y)[x];
                    if (std::fabs(a - b) / (floor_term + a) < float(kEps)) adapt.row(y)[x] = a;
                    else d = 1.0f;
                }
        });
        v1 = std::move(v2);
    }
    const float w2 = float(white * white);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                float* p = rgb.pixel(x, y);
                const float l = lum.row(y)[x];
                if (!(l > 0.0f)) continue;
                const float v = adapt.row(y)[x];
                const float ld = l * (1.0f + v / w2) / (1.0f + v);
                const float g = ld / l * float(k);  // Ld / Lw
                for (int c = 0; c < 3; ++c) p[c] = std::min(1.0f, std::max(0.0f, p[c]) * g);
            }
    });
}

}  // namespace sunshift::post
