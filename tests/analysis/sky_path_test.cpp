// The sky border as one optimal path (sky_path.cpp) on synthetic scenes whose truth is known:
// a smooth sky over a textured ground under a rolled, bumpy horizon, with a swept border
// spoilt by the column walks' spikes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/rng.h>

#include "analysis/analysis_fixture.h"

using namespace sunshift;
using namespace sunshift::analysis;

namespace {

double noise(int x, int y, std::uint64_t seed) { return test::pixel_noise(x, y, seed); }

// The true border: a 25 degree roll with a tree line's bumps of +-2 % of the height.
double truth(double x, int w, int h) {
    return 0.5 * h + std::tan(25.0 * M_PI / 180.0) * (x - 0.5 * w) + 0.02 * h * std::sin(x / 13.0);
}

// Display-encoded RGB: a bright blue gradient above the border, a textured brown-grey field
// below it (grey, not green, so the vegetation rule does not help).
ImageF scene(int w, int h) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            const double n = noise(x, y, 3);
            if (y + 0.5 < truth(x + 0.5, w, h)) {
                p[0] = float(0.45 + 0.2 * y / h + 0.004 * n);
                p[1] = float(0.60 + 0.1 * y / h + 0.004 * n);
                p[2] = float(0.92 + 0.004 * n);
            } else {
                p[0] = float(std::clamp(0.42 + 0.30 * n, 0.0, 1.0));
                p[1] = float(std::clamp(0.38 + 0.30 * n, 0.0, 1.0));
                p[2] = float(std::clamp(0.34 + 0.30 * n, 0.0, 1.0));
            }
        }
    return img;
}

// The true border per column, then spikes: every 29th column three columns run 25 % of
// the height too deep, every 41st three stop 20 % too high.
SkyBorder spoilt_border(int w, int h) {
    SkyBorder b;
    b.found = true;
    for (int x = 0; x < w; ++x) {
        int r = int(std::ceil(truth(x + 0.5, w, h) - 0.5));
        if (x % 29 < 3) r += h / 4;
        if (x % 41 < 3) r -= h / 5;
        b.rows.push_back(std::clamp(r, 0, h));
    }
    return b;
}

// Fraction of columns within `tol` rows of the truth.
double on_truth(const SkyBorder& b, int w, int h, int tol) {
    int good = 0;
    for (int x = 0; x < w; ++x) {
        const int t = std::clamp(int(std::ceil(truth(x + 0.5, w, h) - 0.5)), 0, h);
        good += std::abs(b.rows[std::size_t(x)] - t) <= tol;
    }
    return double(good) / w;
}

}  // namespace

TEST_CASE("sky path: the column walks' spikes are removed, the bumps of the horizon kept", "[analysis][sky]") {
    for (const auto& [w, h] : {std::pair{360, 240}, std::pair{300, 1000}}) {  // 1000 rows: solved at 1/3
        INFO(w << "x" << h);
        const ImageF img = scene(w, h);
        const SkyBorder swept = spoilt_border(w, h);
        REQUIRE(on_truth(swept, w, h, 2) < 0.85);
        const SkyBorder path = refine_border_path(img, swept, SkySegmentSettings{}, ExecContext());
        CHECK(on_truth(path, w, h, 2) >= 0.97);
        CHECK(path.path_moved_px > 0);
        // The horizon of the path is the rolled line.
        const Horizon hz = estimate_horizon(path, w, h, HorizonSettings{});
        CHECK(hz.method == "line");
        CHECK(hz.theta_deg == Approx(25.0).margin(1.0));
    }
}

TEST_CASE("sky path: never below a shore line, off when disabled, the same for any threads", "[analysis][sky]") {
    const int w = 360, h = 240;
    const ImageF img = scene(w, h);
    SkyBorder swept = spoilt_border(w, h);
    // A barrier (a shore line of sky_extend) 10 rows above the truth: the path may descend
    // below a swept row only down to it, so the columns that stopped too high are filled to
    // the barrier, not to the truth.
    swept.barrier.resize(std::size_t(w));
    for (int x = 0; x < w; ++x)
        swept.barrier[std::size_t(x)] = std::max(0, int(std::ceil(truth(x + 0.5, w, h) - 0.5)) - 10);
    const SkyBorder path = refine_border_path(img, swept, SkySegmentSettings{}, ExecContext());
    const SkyBorder free = refine_border_path(img, spoilt_border(w, h), SkySegmentSettings{}, ExecContext());
    for (int x = 0; x < w; ++x) {
        INFO("column " << x);
        CHECK(path.rows[std::size_t(x)] <= std::max(swept.rows[std::size_t(x)], swept.barrier[std::size_t(x)]));
        if (x % 41 < 3 && x % 29 >= 3) {
            CHECK(path.rows[std::size_t(x)] <= swept.barrier[std::size_t(x)]);
            CHECK(free.rows[std::size_t(x)] > swept.barrier[std::size_t(x)]);
        }
    }

    SkySegmentSettings off;
    off.path = false;
    const SkyBorder same = refine_border_path(img, swept, off, ExecContext());
    CHECK(same.rows == swept.rows);
    CHECK(same.path_moved_px == 0);

    const SkyBorder one = refine_border_path(img, spoilt_border(w, h), SkySegmentSettings{}, ExecContext(ExecSettings{1, 16, 0}));
    const SkyBorder two = refine_border_path(img, spoilt_border(w, h), SkySegmentSettings{}, ExecContext(ExecSettings{2, 64, 0}));
    CHECK(one.rows == two.rows);
}

TEST_CASE("sky path: an image with no ground to learn from keeps its border", "[analysis][sky]") {
    const int w = 200, h = 150;
    ImageF img(w, h, 3, 0.6f);
    SkyBorder all;
    all.found = true;
    all.rows.assign(std::size_t(w), h);
    const SkyBorder path = refine_border_path(img, all, SkySegmentSettings{}, ExecContext());
    CHECK(path.rows == all.rows);
}
