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
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "edit/srgb8.h"
#include "imaging/filters.h"

namespace sunshift::edit {

namespace {

// The upsample; each display row is made in `row(y)` (3 W floats) and handed to `done(y)`.
template <class RowFn, class DoneFn>
void upsample_rows(const ImageF& frame, const ImageF& frame_photo, const ImageF& frame_alpha, const ImageF& photo,
                   const ImageF& alpha, const ExecContext& ctx, RowFn&& row, DoneFn&& done) {
    constexpr float e = 1.0f / 1024.0f;
    const int sw = frame.width(), sh = frame.height(), W = photo.width(), H = photo.height();
    // Per frame pixel, premultiplied by the side's weight: sky (a f, a), ground ((1 - a) r,
    // 1 - a). The display's loop is then four multiply-adds per value and two divisions.
    ImageF sky = ImageF::uninitialized(sw, sh, 4), ground = ImageF::uninitialized(sw, sh, 4);
    imaging::parallel_ranges(sh, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < sw; ++x) {
                const float* f = frame.pixel(x, y);
                const float* p = frame_photo.pixel(x, y);
                const float a = frame_alpha.at(x, y, 0);
                float* s4 = sky.pixel(x, y);
                float* g4 = ground.pixel(x, y);
                for (int c = 0; c < 3; ++c) {
                    s4[c] = a * f[c];
                    g4[c] = (1 - a) * (f[c] + e) / (p[c] + e);
                }
                s4[3] = a;
                g4[3] = 1 - a;
            }
    });
    // Separable bilinear (pixel-centre aligned, clamped): the 8 planes first along x to the
    // display's width on the frame's rows, then each display row as the lerp of two of those
    // rows (contiguous: the compiler vectorises it), then the per-pixel mix.
    const float kx = float(sw) / float(W), ky = float(sh) / float(H);
    ImageF wide = ImageF::uninitialized(W, sh, 8);
    imaging::parallel_ranges(sh, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float *s4 = sky.row(y), *g4 = ground.row(y);
            float* o = wide.row(y);
            for (int x = 0; x < W; ++x) {
                const float fx = std::clamp((float(x) + 0.5f) * kx - 0.5f, 0.0f, float(sw - 1));
                const int i0 = std::min(int(fx), sw - 1), i1 = std::min(i0 + 1, sw - 1);
                const float u = fx - float(i0);
                for (int c = 0; c < 4; ++c) {
                    o[8 * x + c] = s4[4 * i0 + c] + u * (s4[4 * i1 + c] - s4[4 * i0 + c]);
                    o[8 * x + 4 + c] = g4[4 * i0 + c] + u * (g4[4 * i1 + c] - g4[4 * i0 + c]);
                }
            }
        }
    });
    imaging::parallel_ranges(H, ctx, [&](int y0, int y1) {
        std::vector<float> v(std::size_t(W) * 8), scratch(std::size_t(W) * 3);
        for (int y = y0; y < y1; ++y) {
            const float fy = std::clamp((float(y) + 0.5f) * ky - 0.5f, 0.0f, float(sh - 1));
            const int ya = std::min(int(fy), sh - 1), yb = std::min(ya + 1, sh - 1);
            const float t = fy - float(ya);
            const float *ra = wide.row(ya), *rb = wide.row(yb);
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = ra[i] + t * (rb[i] - ra[i]);
            const float* A = alpha.row(y);
            const float* P = photo.row(y);
            float* o = row(y, scratch.data());
            for (int x = 0; x < W; ++x) {
                const float* sv = &v[std::size_t(x) * 8];
                const float* gv = sv + 4;
                // A side with no weight around (all sky or all ground) takes the other's value.
                constexpr float kMin = 1e-4f;
                const bool has_sky = sv[3] > kMin, has_ground = gv[3] > kMin;
                const float is = has_sky ? 1.0f / sv[3] : 0.0f, ig = has_ground ? 1.0f / gv[3] : 0.0f;
                const float a = A[x];
                for (int c = 0; c < 3; ++c) {
                    const float g = has_ground ? (P[3 * x + c] + e) * gv[c] * ig - e : 0.0f;
                    const float s = has_sky ? sv[c] * is : g;
                    o[3 * x + c] = std::max(0.0f, a * s + (1 - a) * (has_ground ? g : s));
                }
            }
            done(y, o);
        }
    });
}

}  // namespace

void upsample_frame(const ImageF& frame, const ImageF& frame_photo, const ImageF& frame_alpha, const ImageF& photo,
                    const ImageF& alpha, const ExecContext& ctx, ImageF& out) {
    const int W = photo.width(), H = photo.height();
    if (out.width() != W || out.height() != H || out.channels() != 3) out = ImageF::uninitialized(W, H, 3);
    upsample_rows(
        frame, frame_photo, frame_alpha, photo, alpha, ctx, [&](int y, float*) { return out.row(y); },
        [](int, const float*) {});
}

void upsample_frame_bgr8(const ImageF& frame, const ImageF& frame_photo, const ImageF& frame_alpha,
                         const ImageF& photo, const ImageF& alpha, const ExecContext& ctx, std::vector<std::uint8_t>& out) {
    const int W = photo.width(), H = photo.height();
    out.resize(std::size_t(W) * std::size_t(H) * 3);
    upsample_rows(
        frame, frame_photo, frame_alpha, photo, alpha, ctx, [](int, float* scratch) { return scratch; },
        [&](int y, const float* rgb) { srgb8_row(rgb, W, out.data() + std::size_t(y) * std::size_t(W) * 3); });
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
