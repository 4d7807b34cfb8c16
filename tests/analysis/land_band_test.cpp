// Distant land inside the sky (land_band.cpp) on synthetic views whose truth is known: a
// bright hazy sky, a far range with snow patches, a lake and a snow field, all with blue above
// 128 (the sweep's blue reset lets it through all of them), then dark textured rock.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <sunshift/analysis/analyze.h>

#include "analysis/analysis_fixture.h"

using namespace sunshift;
using namespace sunshift::analysis;

namespace {

constexpr int kW = 480, kH = 400;
constexpr double kTop = 0.50, kLake = 0.58, kSnow = 0.70, kRock = 0.80;  // rows, of the height

// A patch pattern of 3 x 3 pixel blocks: true on about `share` of them.
bool patch(int x, int y, double share, std::uint64_t seed) {
    return test::pixel_noise(x / 3, y / 3, seed) + 0.5 < share;
}

// What the range's column x holds at row y (return false: the sky goes on there instead).
using Range = std::function<bool(int x, int y, float rgb[3])>;

// The far range: blue-grey rock under haze with snow patches (blue >= 0.53 throughout).
bool snowy_range(int x, int y, float rgb[3]) {
    const bool snow = patch(x, y, 0.45, 21);
    const float rock[3] = {0.30f, 0.37f, 0.55f}, white[3] = {0.80f, 0.80f, 0.83f};
    for (int k = 0; k < 3; ++k) rgb[k] = snow ? white[k] : rock[k];
    return true;
}

struct Layout {
    Range range = snowy_range;
    bool textured_ground = true;
};

ImageF view(const Layout& l) {
    ImageF img(kW, kH, 3);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const double v = double(y) / kH, n = 0.004 * test::pixel_noise(x, y, 5);
            float c[3] = {float(0.86 - 0.05 * v), float(0.89 - 0.05 * v), 0.96f};  // the sky
            if (v >= kRock) {
                const float g = l.textured_ground ? (patch(x, y, 0.5, 33) ? 0.48f : 0.22f) : 0.3f;
                c[0] = g; c[1] = g; c[2] = 0.95f * g;
            } else if (v >= kSnow) {
                c[0] = 0.98f; c[1] = 0.98f; c[2] = 0.99f;
            } else if (v >= kLake) {
                c[0] = 0.50f; c[1] = 0.55f; c[2] = 0.66f;
            } else if (v >= kTop) {
                float r[3];
                if (l.range(x, y, r)) std::copy(r, r + 3, c);
            }
            for (int k = 0; k < 3; ++k) img.pixel(x, y)[k] = float(std::clamp(c[k] + n, 0.0, 1.0));
        }
    return img;
}

Horizon level_horizon(double y) { return horizon_from_points(0.0, y, double(kW), y, kW, kH); }

// Columns whose border lies within `tol` rows of `row`.
int columns_at(const SkyBorder& b, double row, int tol) {
    int n = 0;
    for (int r : b.rows) n += std::abs(r - row) <= tol;
    return n;
}

SkyBorder cut(const ImageF& img, const SkyBorder& border, const SkySegmentSettings& s = {},
              const Horizon& hz = level_horizon(kRock * kH), const ExecContext& ctx = ExecContext()) {
    return cut_land_band(img, border, hz, s, ctx);
}

}  // namespace

TEST_CASE("land band: a far range the blue reset let into the sky joins the ground with the lake and snow below it",
          "[analysis][sky][land]") {
    const ImageF img = view(Layout{});
    // The paper's sweep runs through the range, the lake and the snow to the rock.
    const SkyBorder swept = find_sky_border(img, SkySegmentSettings{}, ExecContext());
    REQUIRE(swept.found);
    REQUIRE(columns_at(swept, kRock * kH, 3) >= 0.9 * kW);
    const SkyBorder out = cut(img, swept);
    std::string rows;
    for (int x = 0; x < kW; x += 4) rows += std::to_string(out.rows[std::size_t(x)]) + " ";
    INFO(rows);
    CHECK(columns_at(out, kTop * kH, 2) >= 0.95 * kW);
    CHECK(out.land_px > std::int64_t(0.9 * kW * (kRock - kTop) * kH));
    // The cut is a barrier: the mask's refinement gives nothing below it back to the sky.
    REQUIRE(out.barrier.size() == std::size_t(kW));
    CHECK(*std::max_element(out.barrier.begin(), out.barrier.end()) <= kTop * kH + 2);
    // The horizon follows (a skyline at the range's top).
    const Horizon after = estimate_horizon(out, kW, kH, HorizonSettings{});
    CHECK(0.5 * (after.y_left_px + after.y_right_px) == Approx(kTop * kH).margin(3));
}

TEST_CASE("land band: the range runs on behind a smooth shower between its textured stretches",
          "[analysis][sky][land]") {
    Layout l;
    // A quarter of the width where the range shows no texture (rain over it): smooth, the
    // sky's colour mixed with the rock's.
    l.range = [](int x, int y, float rgb[3]) {
        if (x < 0.35 * kW || x >= 0.60 * kW) return snowy_range(x, y, rgb);
        rgb[0] = 0.62f; rgb[1] = 0.67f; rgb[2] = 0.80f;
        return true;
    };
    const ImageF img = view(l);
    const SkyBorder swept = find_sky_border(img, SkySegmentSettings{}, ExecContext());
    const SkyBorder out = cut(img, swept);
    int in_gap = 0, gap = 0;
    for (int x = int(0.35 * kW); x < int(0.60 * kW); ++x, ++gap) in_gap += std::abs(out.rows[std::size_t(x)] - kTop * kH) <= 2;
    std::string rows;
    for (int x = 0; x < kW; x += 8) rows += std::to_string(out.rows[std::size_t(x)]) + " ";
    INFO(rows);
    CHECK(in_gap == gap);
    CHECK(columns_at(out, kTop * kH, 2) >= 0.95 * kW);
}

TEST_CASE("land band: clouds, a band in a few columns, a smooth ground, a rolled view are left alone",
          "[analysis][sky][land]") {
    const auto unchanged = [](const ImageF& img, const SkySegmentSettings& s = {},
                              const Horizon& hz = level_horizon(kRock * kH)) {
        SkyBorder border;
        border.found = true;
        border.rows.assign(std::size_t(kW), int(kRock * kH));
        const SkyBorder out = cut(img, border, s, hz);
        CHECK(out.land_px == 0);
        CHECK(out.rows == border.rows);
    };
    SECTION("a smooth grey cloud deck darker than the sky") {
        Layout l;
        l.range = [](int, int, float rgb[3]) {
            rgb[0] = 0.55f; rgb[1] = 0.58f; rgb[2] = 0.66f;
            return true;
        };
        unchanged(view(l));
    }
    SECTION("sunlit cumulus tops: textured but brighter than the sky") {
        Layout l;
        l.range = [](int x, int y, float rgb[3]) {
            const float v = patch(x, y, 0.5, 8) ? 1.0f : 0.90f;
            rgb[0] = v; rgb[1] = v; rgb[2] = 1.0f;
            return true;
        };
        unchanged(view(l));
    }
    SECTION("the range in a fifth of the columns only") {
        Layout l;
        l.range = [](int x, int y, float rgb[3]) { return x < kW / 5 && snowy_range(x, y, rgb); };
        unchanged(view(l));
    }
    SECTION("a smooth ground says nothing of land's texture") {
        Layout l;
        l.textured_ground = false;
        unchanged(view(l));
    }
    SECTION("a view rolled by 30 degrees, or the stage off") {
        const double dy = std::tan(30.0 * 3.14159265358979 / 180.0) * kW;
        unchanged(view(Layout{}), SkySegmentSettings{},
                  horizon_from_points(0.0, kRock * kH - dy / 2, double(kW), kRock * kH + dy / 2, kW, kH));
        SkySegmentSettings off;
        off.land_band = false;
        unchanged(view(Layout{}), off);
    }
}

TEST_CASE("land band: the same border for any thread count and tile size", "[analysis][sky][land]") {
    const ImageF img = view(Layout{});
    const SkyBorder swept = find_sky_border(img, SkySegmentSettings{}, ExecContext());
    const SkyBorder one = cut(img, swept, {}, level_horizon(kRock * kH), ExecContext(ExecSettings{1, 16, 0}));
    const SkyBorder two = cut(img, swept, {}, level_horizon(kRock * kH), ExecContext(ExecSettings{2, 64, 0}));
    CHECK(one.rows == two.rows);
    CHECK(one.land_px == two.land_px);
}
