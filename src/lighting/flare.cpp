// The lens flare (include/sunshift/lighting/flare.h has the model).
#include <sunshift/lighting/flare.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <sunshift/core/fast_math.h>

#include "imaging/filters.h"

namespace sunshift::lighting {
namespace {

constexpr double kPi = std::numbers::pi;

// Ghost table: position m along the sun-centre line, radius (fraction of the height),
// intensity and tint. Fixed: a flare is the lens's, the same in every frame.
struct Ghost {
    float m, radius, intensity, tint[3];
};
constexpr Ghost kGhosts[16] = {
    {-0.45f, 0.060f, 0.050f, {0.55f, 0.80f, 1.00f}}, {-0.85f, 0.035f, 0.070f, {1.00f, 0.75f, 0.45f}},
    {-1.30f, 0.110f, 0.030f, {0.60f, 1.00f, 0.70f}}, {0.35f, 0.025f, 0.080f, {1.00f, 0.60f, 0.85f}},
    {-0.20f, 0.045f, 0.045f, {0.70f, 0.70f, 1.00f}}, {-1.60f, 0.160f, 0.020f, {1.00f, 0.85f, 0.60f}},
    {0.55f, 0.070f, 0.030f, {0.65f, 0.95f, 1.00f}},  {-0.65f, 0.020f, 0.090f, {1.00f, 0.95f, 0.70f}},
    {-1.05f, 0.050f, 0.040f, {0.80f, 0.65f, 1.00f}}, {0.15f, 0.015f, 0.100f, {1.00f, 0.80f, 0.60f}},
    {-0.30f, 0.090f, 0.025f, {0.60f, 1.00f, 0.90f}}, {-1.45f, 0.040f, 0.050f, {1.00f, 0.70f, 0.70f}},
    {0.45f, 0.040f, 0.040f, {0.70f, 0.85f, 1.00f}},  {-0.95f, 0.130f, 0.020f, {1.00f, 0.90f, 0.80f}},
    {-0.55f, 0.030f, 0.060f, {0.75f, 1.00f, 0.75f}}, {-1.20f, 0.025f, 0.070f, {1.00f, 0.75f, 0.95f}},
};

// The aperture polygon: a regular n-gon of circumradius 1 (n >= 3; vertices at angles
// 2 pi m / n), as its edges' unit normals. polygon_radius is the point's support ratio,
// max_k (p . n_k) / cos(pi / n): 1 on the edge, < 1 inside (n < 3: the plain radius).
struct Aperture {
    int n = 0;
    float nx[16] = {}, ny[16] = {}, inv_apothem = 1;
    explicit Aperture(int blades) : n(blades >= 3 ? std::min(blades, 16) : 0) {
        for (int k = 0; k < n; ++k) {
            const double t = (k + 0.5) * 2.0 * kPi / n;
            nx[k] = float(std::cos(t));
            ny[k] = float(std::sin(t));
        }
        if (n) inv_apothem = float(1.0 / std::cos(kPi / n));
    }
    float radius(float dx, float dy) const {
        if (n == 0) return std::sqrt(dx * dx + dy * dy);
        float m = -1e30f;
        for (int k = 0; k < n; ++k) m = std::max(m, dx * nx[k] + dy * ny[k]);
        return m * inv_apothem;
    }
};

float smoothstep(float a, float b, float x) {
    const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

}  // namespace

double flare_weight(const FlareInput& in, const FlareSettings& s, int w, int h) {
    const double out_x = std::max({0.0, -in.sun_x, in.sun_x - w}), out_y = std::max({0.0, -in.sun_y, in.sun_y - h});
    const double sigma = 0.25 * h, d2 = (out_x * out_x + out_y * out_y) / (sigma * sigma);
    const double fade = std::exp(-0.5 * d2);
    return std::max(0.0, s.strength * std::clamp(in.visible, 0.0, 1.0) * std::clamp(in.brightness, 0.0, 1.0) * fade);
}

double add_flare(ImageF& image, const FlareInput& in, const FlareSettings& s, const ExecContext& ctx) {
    const int w = image.width(), h = image.height();
    const double weight = flare_weight(in, s, w, h);
    if (!(weight > 1e-6) || image.channels() < 3) return 0.0;
    const float cmax = std::max({in.colour[0], in.colour[1], in.colour[2], 1e-12f});
    const float col[3] = {float(weight) * in.colour[0] / cmax, float(weight) * in.colour[1] / cmax,
                          float(weight) * in.colour[2] / cmax};
    const float sx = float(in.sun_x), sy = float(in.sun_y), cx = 0.5f * float(w), cy = 0.5f * float(h);
    const float H = float(h);
    const int ghosts = std::clamp(s.ghosts, 0, 16);
    const int k = s.blades <= 0 ? 0 : (s.blades % 2 == 1 ? s.blades : s.blades / 2);
    const float halo_r = 0.4f * H, halo_w = 0.012f * H, star_len = 0.18f * H;
    const float ghost_gain = float(s.ghost_strength), halo_gain = float(s.halo) * 0.035f, star_gain = float(s.star) * 0.5f;
    const Aperture aperture(s.blades);
    const float star_r = 1.5f * star_len;  // the starburst's reach, with a window to 0 there
    // Each part over its own box (the frame is mostly untouched): per row, the x-range of
    // every ghost, the halo's annulus and the starburst's disc.
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* row = image.row(y);
            const float py = float(y) + 0.5f;
            auto span = [&](float cx0, float half, int& xa, int& xb) {
                xa = std::max(0, int(std::floor(cx0 - half)));
                xb = std::min(w, int(std::ceil(cx0 + half)) + 1);
            };
            auto screen = [&](int x, const float add[3]) {
                float* o = row + 3 * x;
                for (int c = 0; c < 3; ++c) o[c] += std::min(add[c] * col[c], 1.0f) * (1.0f - std::clamp(o[c], 0.0f, 1.0f));
            };
            // Ghosts.
            for (int i = 0; i < ghosts && ghost_gain > 0.0f; ++i) {
                const Ghost& g = kGhosts[i];
                const float gx = cx + g.m * (sx - cx), gy = cy + g.m * (sy - cy), r = g.radius * H;
                if (std::fabs(py - gy) > 1.2f * r) continue;
                int xa, xb;
                span(gx, 1.2f * r, xa, xb);
                for (int x = xa; x < xb; ++x) {
                    const float q = aperture.radius((float(x) + 0.5f - gx) / r, (py - gy) / r);
                    if (q >= 1.0f) continue;
                    // Flat inside, a brighter rim, a soft edge.
                    const float v = g.intensity * ghost_gain * (0.6f + 0.4f * smoothstep(0.6f, 0.95f, q)) *
                                    (1.0f - smoothstep(0.9f, 1.0f, q));
                    const float add[3] = {v * g.tint[0], v * g.tint[1], v * g.tint[2]};
                    screen(x, add);
                }
            }
            const float dy = py - sy;
            // Halo: red outside, blue inside; the annulus |r - halo_r| < 3 w on this row.
            const float r_out = halo_r + 3.0f * halo_w, r_in = halo_r - 3.0f * halo_w;
            if (halo_gain > 0.0f && std::fabs(dy) < r_out) {
                const float ho = std::sqrt(r_out * r_out - dy * dy);
                const float hi = std::fabs(dy) < r_in ? std::sqrt(r_in * r_in - dy * dy) : 0.0f;
                for (int side = 0; side < 2; ++side) {
                    int xa, xb;
                    const float mid = side == 0 ? sx - 0.5f * (ho + hi) : sx + 0.5f * (ho + hi);
                    span(mid, 0.5f * (ho - hi) + 1.0f, xa, xb);
                    for (int x = xa; x < xb; ++x) {
                        const float dx = float(x) + 0.5f - sx, r = std::sqrt(dx * dx + dy * dy);
                        if (std::fabs(r - halo_r) >= 3.0f * halo_w || (side == 0) != (dx < 0.0f)) continue;
                        const float shift[3] = {0.6f * halo_w, 0.0f, -0.6f * halo_w};
                        float add[3];
                        for (int c = 0; c < 3; ++c) {
                            // (1 - t^2 / 9)^4: a bump like exp(-t^2 / 2) (equal at 0 and near 1.5), 0 from 3.
                            const float t = (r - halo_r - shift[c]) / halo_w, b = std::max(0.0f, 1.0f - t * t / 9.0f);
                            const float b2 = b * b;
                            add[c] = halo_gain * b2 * b2;
                        }
                        screen(x, add);
                    }
                }
            }
            // Starburst: |cos(k phi)| = |Re((dx + i dy)^k)| / r^k, k complex products (no atan2).
            if (k > 0 && star_gain > 0.0f && std::fabs(dy) < star_r) {
                int xa, xb;
                span(sx, std::sqrt(star_r * star_r - dy * dy), xa, xb);
                for (int x = xa; x < xb; ++x) {
                    const float dx = float(x) + 0.5f - sx, r2 = dx * dx + dy * dy;
                    if (r2 >= star_r * star_r) continue;
                    const float r = std::sqrt(std::max(r2, 1e-6f)), ux = dx / r, uy = dy / r;
                    float re = 1.0f, im = 0.0f;
                    for (int j = 0; j < k; ++j) {
                        const float t = re * ux - im * uy;
                        im = re * uy + im * ux;
                        re = t;
                    }
                    float a = re * re;  // cos^2
                    a *= a;
                    a *= a;
                    a *= a;  // cos^16
                    a = a * a * a;  // cos^48
                    const float win = 1.0f - r2 / (star_r * star_r);
                    const float v = star_gain * a * win * win * fast_exp2(-1.4426950f * r / star_len) * std::min(1.0f, 0.02f * H / std::max(r, 1e-3f));
                    const float add[3] = {v, v, v};
                    screen(x, add);
                }
            }
        }
    });
    return weight;
}

}  // namespace sunshift::lighting
