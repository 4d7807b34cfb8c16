// The photo sun's lens-flare ghosts (analysis/flare_ghosts.cpp): a coloured disc of added light
// on the line through the sun and the image centre is found with its light; grey light, light
// off that line, an unclipped sun or a plain ground give none; 1 and 2 threads agree; the
// example photo's green ghost is found at every size.
#include <catch2/catch.hpp>

#include <cmath>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>

#include "analysis/analysis_fixture.h"
#include "imaging/filters.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::analysis;

namespace {

constexpr int kW = 600, kH = 400;

// Linear photo: sky above row 130 (alpha 1), textured brown-green ground below; plus a ghost
// of `light` at (gx, gy), radius gr, flat with a soft edge (0.8 gr .. 1.2 gr).
struct Synthetic {
    ImageF rgb, alpha;
};
Synthetic scene_with_ghost(double gx, double gy, double gr, const float light[3]) {
    Synthetic s{ImageF(kW, kH, 3), ImageF(kW, kH, 1)};
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            float* p = s.rgb.pixel(x, y);
            const bool sky = y < 130;
            s.alpha.at(x, y, 0) = sky ? 1.0f : 0.0f;
            const double n = test::pixel_noise(x, y, 7);
            if (sky) {
                p[0] = 0.20f, p[1] = 0.35f, p[2] = 0.80f;
            } else {
                p[0] = float(0.12 + 0.06 * n), p[1] = float(0.10 + 0.05 * n), p[2] = float(0.04 + 0.02 * n);
            }
            const double d = std::hypot(x + 0.5 - gx, y + 0.5 - gy);
            const double w = std::clamp((1.2 * gr - d) / (0.4 * gr), 0.0, 1.0);
            for (int c = 0; c < 3; ++c) p[c] += float(w) * light[c];
        }
    return s;
}

SunObservation clipped_sun() {
    SunObservation sun;
    sun.present = true;
    sun.clipped = true;
    sun.x = 200;  // in the sky; the axis runs through (300, 200) to the mirror point (400, 340)
    sun.y = 60;
    sun.radius_px = 10;
    return sun;
}

// On the axis at t = 1.8: S + 1.8 (C - S).
constexpr double kGx = 200 + 1.8 * 100, kGy = 60 + 1.8 * 140, kGr = 14;
constexpr float kGreen[3] = {0.03f, 0.10f, 0.05f};  // about the ground's own light, as the example's

}  // namespace

TEST_CASE("flare ghosts: a green disc on the sun's axis is found with its light", "[analysis][sun][ghosts]") {
    const Synthetic s = scene_with_ghost(kGx, kGy, kGr, kGreen);
    const std::vector<FlareGhost> g = detect_flare_ghosts(s.rgb, s.alpha, clipped_sun(), SunSettings{}, ExecContext());
    REQUIRE(g.size() == 1);
    CHECK(g[0].x == Approx(kGx).margin(3.0));
    CHECK(g[0].y == Approx(kGy).margin(3.0));
    CHECK(g[0].radius_px > 0.7 * kGr);
    CHECK(g[0].radius_px < 1.4 * kGr);
    REQUIRE(g[0].profile.size() == FlareGhost::profile_size());
    // The inner rings hold the added light: each cell (a median over a few noisy pixels)
    // within 0.02 + 40 %, the mean of the sectors of rings 2-5 within 20 %; the last ring is 0.
    for (int c = 0; c < 3; ++c) {
        double sum = 0;
        int n = 0;
        for (int ring = 2; ring <= 5; ++ring)
            for (int sector = 0; sector < FlareGhost::kGhostSectors; ++sector) {
                INFO("ring " << ring << " sector " << sector << " channel " << c);
                const float v = g[0].profile[std::size_t((ring * FlareGhost::kGhostSectors + sector) * 3 + c)];
                CHECK(v == Approx(kGreen[c]).margin(0.4 * kGreen[c] + 0.02));
                sum += v;
                ++n;
            }
        CHECK(sum / n == Approx(kGreen[c]).epsilon(0.2));
        for (int sector = 0; sector < FlareGhost::kGhostSectors; ++sector)
            CHECK(g[0].profile[std::size_t(((FlareGhost::kGhostRings - 1) * FlareGhost::kGhostSectors + sector) * 3 + c)] == 0.0f);
    }
    // The same for 1 and 2 threads.
    const auto one = detect_flare_ghosts(s.rgb, s.alpha, clipped_sun(), SunSettings{}, ExecContext(ExecSettings{1, 16, 0}));
    REQUIRE(one.size() == 1);
    CHECK(one[0].x == g[0].x);
    CHECK(one[0].profile == g[0].profile);
}

TEST_CASE("flare ghosts: none for grey light, light off the axis, an unclipped sun, a plain ground or when off",
          "[analysis][sun][ghosts]") {
    // Grey light strong enough to score 3.7 (as a green one would): refused for its colour.
    const float grey[3] = {0.12f, 0.12f, 0.12f}, none[3] = {0, 0, 0};
    const SunObservation sun = clipped_sun();
    CHECK(detect_flare_ghosts(scene_with_ghost(kGx, kGy, kGr, grey).rgb, scene_with_ghost(kGx, kGy, kGr, grey).alpha,
                              sun, SunSettings{}, ExecContext())
              .empty());
    const Synthetic plain = scene_with_ghost(kGx, kGy, kGr, none);
    CHECK(detect_flare_ghosts(plain.rgb, plain.alpha, sun, SunSettings{}, ExecContext()).empty());
    // 120 px (17 % of the diagonal) across the axis: a green thing of the scene, not a ghost.
    const Synthetic off = scene_with_ghost(kGx + 100, kGy - 70, kGr, kGreen);
    CHECK(detect_flare_ghosts(off.rgb, off.alpha, sun, SunSettings{}, ExecContext()).empty());
    const Synthetic on = scene_with_ghost(kGx, kGy, kGr, kGreen);
    SunObservation dim = sun;
    dim.clipped = false;
    CHECK(detect_flare_ghosts(on.rgb, on.alpha, dim, SunSettings{}, ExecContext()).empty());
    SunObservation absent = sun;
    absent.present = false;
    CHECK(detect_flare_ghosts(on.rgb, on.alpha, absent, SunSettings{}, ExecContext()).empty());
    SunSettings off_setting;
    off_setting.ghosts = false;
    CHECK(detect_flare_ghosts(on.rgb, on.alpha, sun, off_setting, ExecContext()).empty());
}

TEST_CASE("real photos: the example's green flare ghost is found at full, half and quarter size",
          "[analysis][photos][sun][ghosts]") {
    io::LoadedImage img;
    REQUIRE(io::read_image(test::example_photo().string(), img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
    REQUIRE(sc.ghosts.size() == 1);
    // Below the sun and right of the mirror point, on the meadow (looked at: 1265, 937).
    CHECK(sc.ghosts[0].x == Approx(1265).margin(12));
    CHECK(sc.ghosts[0].y == Approx(937).margin(12));
    CHECK(sc.ghosts[0].radius_px == Approx(17).margin(6));
    // Its colours as seen: a cyan core (blue above red), a green ring (green above both).
    const auto ring_mean = [&](int ring, int c) {
        double m = 0;
        for (int sector = 0; sector < FlareGhost::kGhostSectors; ++sector)
            m += sc.ghosts[0].profile[std::size_t((ring * FlareGhost::kGhostSectors + sector) * 3 + c)];
        return m / FlareGhost::kGhostSectors;
    };
    CHECK(ring_mean(1, 2) > ring_mean(1, 0) + 0.1);
    CHECK(ring_mean(5, 1) > ring_mean(5, 0) + 0.1);
    CHECK(ring_mean(5, 1) > ring_mean(5, 2) + 0.1);
    for (int k : {2, 4}) {
        io::LoadedImage small = img;
        small.rgb = imaging::downsample(img.rgb, k, ExecContext());
        Scene s2;
        REQUIRE(analyze(small.rgb, small.info, AnalysisSettings{}, ExecContext(), s2).is_ok());
        REQUIRE(s2.ghosts.size() == 1);
        CHECK(s2.ghosts[0].x * k == Approx(1265).margin(12));
        CHECK(s2.ghosts[0].y * k == Approx(937).margin(12));
    }
}
