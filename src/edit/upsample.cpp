// The preview's upsample to the display (session.h: upsample_frame) and the display's area
// resampling.
//
// A reduced frame is sharp only at its own scale; bilinear upsampling blurs the foreground's
// texture and mixes sky into ground along the skyline (a light halo over dark trees, a dark
// one under a bright sky). Here the two sides are interpolated apart:
//   sky(x)        = sum_i w_i a_i f_i / sum_i w_i a_i                   (w_i bilinear weights)
//   ground(x)     = (P(x) + e) sum_i w_i (1 - a_i) r_i / sum_i w_i (1 - a_i) - e,
//                   r_i = (f_i + e) / (p_i + e)
//   out(x)        = A(x) sky(x) + (1 - A(x)) ground(x)
// with f the frame, p and a the photo and sky alpha at the frame's scale, P and A at the
// display's. The foreground's relighting is close to a per-pixel gain of the photo (colour
// transfer, Hunt, shadows are smooth at the frame's scale), so the ratio r carries it and the
// display's own photo P brings back the texture; e = 1/64 keeps r bounded in the dark.
#include <sunshift/edit/session.h>

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "imaging/filters.h"

namespace sunshift::edit {

void upsample_frame(const ImageF& frame, const ImageF& frame_photo, const ImageF& frame_alpha, const ImageF& photo,
                    const ImageF& alpha, const ExecContext& ctx, ImageF& out) {
    constexpr float e = 1.0f / 1024.0f;
    const int sw = frame.width(), sh = frame.height(), W = photo.width(), H = photo.height();
    if (out.width() != W || out.height() != H || out.channels() != 3) out = ImageF::uninitialized(W, H, 3);
    const float kx = float(sw) / float(W), ky = float(sh) / float(H);
    imaging::parallel_ranges(H, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            // Pixel-centre aligned source coordinate, clamped to the frame.
            const float fy = std::clamp((float(y) + 0.5f) * ky - 0.5f, 0.0f, float(sh - 1));
            const int ya = std::min(int(fy), sh - 1), yb = std::min(ya + 1, sh - 1);
            const float ty = fy - float(ya);
            for (int x = 0; x < W; ++x) {
                const float fx = std::clamp((float(x) + 0.5f) * kx - 0.5f, 0.0f, float(sw - 1));
                const int xa = std::min(int(fx), sw - 1), xb = std::min(xa + 1, sw - 1);
                const float tx = fx - float(xa);
                const int xs[4] = {xa, xb, xa, xb}, ys[4] = {ya, ya, yb, yb};
                const float w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
                float sky[3] = {0, 0, 0}, ratio[3] = {0, 0, 0}, plain[3] = {0, 0, 0}, ws = 0, wg = 0;
                for (int i = 0; i < 4; ++i) {
                    const float* f = frame.pixel(xs[i], ys[i]);
                    const float* p = frame_photo.pixel(xs[i], ys[i]);
                    const float a = frame_alpha.at(xs[i], ys[i], 0);
                    const float as = w[i] * a, ag = w[i] * (1 - a);
                    ws += as;
                    wg += ag;
                    for (int c = 0; c < 3; ++c) {
                        sky[c] += as * f[c];
                        ratio[c] += ag * (f[c] + e) / (p[c] + e);
                        plain[c] += w[i] * f[c];
                    }
                }
                const float A = alpha.at(x, y, 0);
                const float* P = photo.pixel(x, y);
                float* o = out.pixel(x, y);
                constexpr float kMin = 1e-4f;  // no weight on a side: plain bilinear for it
                for (int c = 0; c < 3; ++c) {
                    const float s = ws > kMin ? sky[c] / ws : plain[c];
                    const float g = wg > kMin ? (P[c] + e) * ratio[c] / wg - e : plain[c];
                    o[c] = std::max(0.0f, A * s + (1 - A) * g);
                }
            }
        }
    });
}

ImageF resize_area(const ImageF& src, int width, int height) {
    if (src.width() == width && src.height() == height) return src;
    const int type = CV_MAKETYPE(CV_32F, src.channels());
    const cv::Mat in(src.height(), src.width(), type, const_cast<float*>(src.data().data()));
    ImageF out(width, height, src.channels());
    cv::Mat o(height, width, type, out.data().data());
    cv::resize(in, o, o.size(), 0, 0, width < src.width() ? cv::INTER_AREA : cv::INTER_LINEAR);
    return out;
}

}  // namespace sunshift::edit
