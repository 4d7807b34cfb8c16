// The lens flare (include/sunshift/lighting/flare.h has the model).
#include <sunshift/lighting/flare.h>

#include <algorithm>
#include <cmath>
#include <numbers>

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

// Distance-like value of point (dx, dy) from a regular n-gon of circumradius 1 (n >= 3): the
// polygon's support r / r_poly(phi), 1 on its edge; n = 0: a circle.
float polygon_radius(float dx, float dy, int n) {
    const float r = std::hypot(dx, dy);
    if (n < 3) return r;
    const float sector = float(2.0 * kPi) / float(n);
    float phi = std::atan2(dy, dx);
    phi = phi - sector * std::floor(phi / sector) - 0.5f * sector;  // in [-sector/2, sector/2]
    return r * std::cos(phi) / std::cos(0.5f * sector);
}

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
    const float ghost_gain = float(s.ghost_strength), halo_gain = float(s.halo) * 0.06f, star_gain = float(s.star) * 0.5f;
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* row = image.row(y);
            const float py = float(y) + 0.5f;
            for (int x = 0; x < w; ++x) {
                const float px = float(x) + 0.5f;
                float add[3] = {0, 0, 0};
                // Ghosts.
                for (int i = 0; i < ghosts && ghost_gain > 0.0f; ++i) {
                    const Ghost& g = kGhosts[i];
                    const float gx = cx + g.m * (sx - cx), gy = cy + g.m * (sy - cy), r = g.radius * H;
                    const float dx = px - gx, dy = py - gy;
                    if (std::fabs(dx) > 1.2f * r || std::fabs(dy) > 1.2f * r) continue;
                    const float q = polygon_radius(dx / r, dy / r, s.blades);
                    if (q >= 1.0f) continue;
                    // Flat inside, a brighter rim, a soft edge.
                    const float v = g.intensity * ghost_gain * (0.6f + 0.4f * smoothstep(0.6f, 0.95f, q)) * (1.0f - smoothstep(0.9f, 1.0f, q));
                    for (int c = 0; c < 3; ++c) add[c] += v * g.tint[c];
                }
                const float dx = px - sx, dy = py - sy, r = std::hypot(dx, dy);
                // Halo: red outside, blue inside.
                if (halo_gain > 0.0f && std::fabs(r - halo_r) < 4.0f * halo_w) {
                    const float shift[3] = {0.6f * halo_w, 0.0f, -0.6f * halo_w};
                    for (int c = 0; c < 3; ++c) {
                        const float t = (r - halo_r - shift[c]) / halo_w;
                        add[c] += halo_gain * std::exp(-0.5f * t * t);
                    }
                }
                // Starburst.
                if (k > 0 && star_gain > 0.0f && r < 6.0f * star_len) {
                    const float phi = std::atan2(dy, dx);
                    float a = std::fabs(std::cos(float(k) * phi));
                    a *= a;
                    a *= a;
                    a *= a;
                    a *= a;  // ^16
                    a = a * a * a;  // ^48
                    const float v = star_gain * a * std::exp(-r / star_len) * std::min(1.0f, 0.02f * H / std::max(r, 1e-3f));
                    for (int c = 0; c < 3; ++c) add[c] += v;
                }
                float* o = row + 3 * x;
                for (int c = 0; c < 3; ++c) o[c] += add[c] * col[c] * (1.0f - std::clamp(o[c], 0.0f, 1.0f));
            }
        }
    });
    return weight;
}

}  // namespace sunshift::lighting
