// Hazy distant land above the border (haze_band.cpp) on synthetic columns whose truth is
// known: a sky line, then Koschmieder's mix c = G t + S (1 - t) stepping in at the true
// skyline and ramping on past the swept border into the ground.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include <sunshift/analysis/analyze.h>

#include "analysis/analysis_fixture.h"

using namespace sunshift;
using namespace sunshift::analysis;

namespace {

constexpr float kSky[3] = {0.74f, 0.78f, 0.84f};
constexpr float kGround[3] = {0.30f, 0.36f, 0.24f};

// What a column holds at row y, given the true skyline `top` and the swept border `b`:
// t(y) the land's transmittance (0 = sky).
using Transmittance = std::function<double(int x, int y)>;

// Display RGB: the sky darkening slightly downwards, the mix where t > 0, JPEG-like noise.
ImageF scene(int w, int h, const Transmittance& t, const float* sky = kSky, const float* ground = kGround) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double tr = t(x, y), n = 0.004 * test::pixel_noise(x, y, 11);
            for (int k = 0; k < 3; ++k) {
                const double s = sky[k] - 0.04 * y / h;
                img.pixel(x, y)[k] = float(std::clamp(ground[k] * tr + s * (1.0 - tr) + n, 0.0, 1.0));
            }
        }
    return img;
}

// Haze: a step to t0 at `top`, a ramp through t(b) = 0.65 at the border, land (t = 1) ten
// rows of h/240 further down.
Transmittance hazy(int top, int b, int h) {
    const double tail = 10.0 * h / 240.0;
    return [=](int, int y) {
        if (y < top) return 0.0;
        if (y < b) return 0.15 + 0.5 * double(y - top) / double(b - top);
        return std::min(1.0, 0.65 + 0.35 * (y - b) / tail);
    };
}

SkyBorder level_border(int w, int b) {
    SkyBorder s;
    s.found = true;
    s.rows.assign(std::size_t(w), b);
    return s;
}

Horizon level_horizon(int w, int h, double y) {
    return horizon_from_points(0.0, y, double(w), y, w, h);
}

}  // namespace

TEST_CASE("haze band: the border moves up to the step where hazy land begins", "[analysis][sky][haze]") {
    for (const auto& [w, h] : {std::pair{320, 240}, std::pair{600, 1000}}) {  // 1000 rows: a working copy at 1/3
        INFO(w << "x" << h);
        const int top = int(0.42 * h), b = int(0.47 * h);
        const ImageF img = scene(w, h, hazy(top, b, h));
        const Horizon hz = level_horizon(w, h, b);
        const SkyBorder out = trim_haze_band(img, level_border(w, b), hz, SkySegmentSettings{}, ExecContext());
        const int f = h > 480 ? 3 : 1;
        int on = 0;
        for (int x = 0; x < w; ++x) on += std::abs(out.rows[std::size_t(x)] - top) <= f;
        CHECK(on >= 0.95 * w);
        CHECK(out.haze_px > std::int64_t(0.9 * w * (b - top)));
        // The horizon follows the trimmed border.
        const Horizon after = estimate_horizon(out, w, h, HorizonSettings{});
        CHECK(0.5 * (after.y_left_px + after.y_right_px) == Approx(top).margin(f + 0.5));
    }
}

TEST_CASE("haze band: no band where the border is an edge, the sky only darkens, or a cloud deck is darker than the land",
          "[analysis][sky][haze]") {
    const int w = 320, h = 240, b = 113;
    const Horizon hz = level_horizon(w, h, b);
    const auto unchanged = [&](const ImageF& img) {
        const SkyBorder out = trim_haze_band(img, level_border(w, b), hz, SkySegmentSettings{}, ExecContext());
        CHECK(out.haze_px == 0);
        CHECK(out.rows == level_border(w, b).rows);
    };
    SECTION("a clear skyline: sky straight onto land") {
        unchanged(scene(w, h, [&](int, int y) { return y < b ? 0.0 : 1.0; }));
    }
    SECTION("a sky darkening smoothly towards the horizon (vignetting), then an edge") {
        unchanged(scene(w, h, [&](int, int y) {
            if (y >= b) return 1.0;
            const double u = std::max(0.0, double(y - (b - 30)) / 30.0);
            return 0.4 * u * u;  // no step anywhere
        }));
    }
    SECTION("a grey cloud base darker than the sea under it") {
        const float sea[3] = {0.42f, 0.47f, 0.50f};
        // t > 1: beyond the ground colour (c = G t + S (1 - t) overshoots G).
        unchanged(scene(w, h, [&](int, int y) {
            if (y < b - 12) return 0.0;
            if (y < b) return 1.1 + 0.04 * (y - (b - 12));
            return 1.0;
        }, kSky, sea));
    }
    SECTION("haze in a fifth of the columns only") {
        const Transmittance band = hazy(100, b, h);
        unchanged(scene(w, h, [&](int x, int y) { return x < w / 5 ? band(x, y) : (y < b ? 0.0 : 1.0); }));
    }
}

TEST_CASE("haze band: only near the horizon, off when disabled, the same for any threads", "[analysis][sky][haze]") {
    const int w = 320, h = 240, top = 100, b = 113;
    const ImageF img = scene(w, h, hazy(top, b, h));
    // A horizon a quarter of the height below the border: the border is a cloud's edge.
    const SkyBorder far = trim_haze_band(img, level_border(w, b), level_horizon(w, h, b + h / 4),
                                         SkySegmentSettings{}, ExecContext());
    CHECK(far.haze_px == 0);
    // No horizon to be near (a sky-only guess): nothing.
    Horizon none = level_horizon(w, h, h);
    none.method = "sky_only";
    CHECK(trim_haze_band(img, level_border(w, b), none, SkySegmentSettings{}, ExecContext()).haze_px == 0);
    SkySegmentSettings off;
    off.haze = false;
    CHECK(trim_haze_band(img, level_border(w, b), level_horizon(w, h, b), off, ExecContext()).haze_px == 0);

    // Threads and tiles change nothing; a rolled border is trimmed column by column.
    SkyBorder rolled;
    rolled.found = true;
    const auto row = [&](int x) { return int(std::lround(b + 0.15 * (x - 0.5 * w))); };
    for (int x = 0; x < w; ++x) rolled.rows.push_back(row(x));
    const ImageF tilted = scene(w, h, [&](int x, int y) { return hazy(row(x) - 13, row(x), h)(x, y); });
    const Horizon hz = horizon_from_points(0.0, row(0), double(w), row(w), w, h);
    const SkyBorder one = trim_haze_band(tilted, rolled, hz, SkySegmentSettings{}, ExecContext(ExecSettings{1, 16, 0}));
    const SkyBorder two = trim_haze_band(tilted, rolled, hz, SkySegmentSettings{}, ExecContext(ExecSettings{2, 64, 0}));
    CHECK(one.rows == two.rows);
    int on = 0;
    for (int x = 0; x < w; ++x) on += std::abs(one.rows[std::size_t(x)] - (row(x) - 13)) <= 1;
    CHECK(on >= 0.9 * w);
}

TEST_CASE("haze band: a steeply rolled view (55 degrees) is trimmed to its skyline by the search along rows", "[analysis][sky][haze]") {
    const int w = 320, h = 320;
    const double roll = 55.0 * M_PI / 180.0, slope = std::tan(roll), band = 10.0;  // band across the line, px
    const auto skyline = [&](double x) { return 0.5 * h + slope * (x - 0.5 * w); };
    // Perpendicular distance below the true skyline (into the land, which lies left of it).
    const auto depth = [&](int x, int y) { return (y + 0.5 - skyline(x + 0.5)) * std::cos(roll); };
    const ImageF img = scene(w, h, [&](int x, int y) {
        const double s = depth(x, y);
        if (s < 0.0) return 0.0;
        if (s < band) return 0.15 + 0.5 * s / band;
        return std::min(1.0, 0.65 + 0.35 * (s - band) / 10.0);
    });
    // The swept border inside the ramp, `band` px across the line below the skyline.
    SkyBorder swept;
    swept.found = true;
    for (int x = 0; x < w; ++x)
        swept.rows.push_back(std::clamp(int(std::lround(skyline(x + 0.5) + band / std::cos(roll))), 0, h));
    // (the horizon is that border's line)
    const double below = band / std::cos(roll);
    const Horizon hz = horizon_from_points(0.0, skyline(0.0) + below, double(w), skyline(w) + below, w, h);
    REQUIRE(hz.theta_deg > 45.0);
    const SkyBorder out = trim_haze_band(img, swept, hz, SkySegmentSettings{}, ExecContext());
    int inside = 0, on = 0, before = 0;
    for (int x = 0; x < w; ++x) {
        const double truth = skyline(x + 0.5);
        if (truth < 8 || truth > h - 8) continue;
        ++inside;
        on += std::fabs(out.rows[std::size_t(x)] - truth) <= 4.0;  // 4 px: one cell across a 55 degree edge
        before += std::fabs(swept.rows[std::size_t(x)] - truth) <= 4.0;
    }
    REQUIRE(inside > 100);
    CHECK(before == 0);
    CHECK(on >= 0.8 * inside);
    // Threads change nothing on this path either.
    CHECK(trim_haze_band(img, swept, hz, SkySegmentSettings{}, ExecContext(ExecSettings{1, 16, 0})).rows ==
          trim_haze_band(img, swept, hz, SkySegmentSettings{}, ExecContext(ExecSettings{2, 64, 0})).rows);
}
