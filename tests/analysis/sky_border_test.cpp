// Shen & Wang's sky border: closed-form energy, the one-pass sweep against a brute-force
// sweep, and borders/masks on synthetic landscapes with a known skyline.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/rng.h>

#include "analysis/analysis_fixture.h"

using namespace sunshift;
using namespace sunshift::analysis;

TEST_CASE("border energy J_t has its closed form for diagonal covariances", "[analysis][sky]") {
    // Diagonal covariances: |S| is the product, l1 the largest entry.
    const double s[9] = {4, 0, 0, 0, 9, 0, 0, 0, 1};
    const double g[9] = {2, 0, 0, 0, 3, 0, 0, 0, 5};
    const double gamma = 2.0;
    const double expected = 1.0 / (gamma * 36.0 + 30.0 + gamma * 9.0 + 5.0);
    CHECK(border_energy(s, g, gamma) == Approx(expected).epsilon(1e-12));
    // A rotated covariance keeps its determinant and eigenvalues.
    const double c = std::cos(0.3), sn = std::sin(0.3);
    // R diag(4, 9, 1) R^T for a rotation about z.
    const double r[9] = {4 * c * c + 9 * sn * sn, (4 - 9) * c * sn, 0, (4 - 9) * c * sn,
                         4 * sn * sn + 9 * c * c, 0, 0, 0, 1};
    CHECK(border_energy(r, g, gamma) == Approx(expected).epsilon(1e-9));
}

namespace {

// Brute force: for every t, walk every column for its first gradient above t, build both
// classes' covariances from scratch, keep the best J_t. Same gradient definition.
double brute_force_threshold(const ImageF& d, const SkySegmentSettings& s) {
    const int w = d.width(), h = d.height();
    std::vector<float> grey(std::size_t(w) * h), grad(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = d.pixel(x, y);
            grey[std::size_t(y) * w + x] = 255.0f * (0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]);
        }
    const auto g = [&](int x, int y) {
        x = std::clamp(x, 0, w - 1);
        y = std::clamp(y, 0, h - 1);
        return grey[std::size_t(y) * w + x];
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float gx = (g(x + 1, y - 1) + 2 * g(x + 1, y) + g(x + 1, y + 1)) -
                             (g(x - 1, y - 1) + 2 * g(x - 1, y) + g(x - 1, y + 1));
            const float gy = (g(x - 1, y + 1) + 2 * g(x, y + 1) + g(x + 1, y + 1)) -
                             (g(x - 1, y - 1) + 2 * g(x, y - 1) + g(x + 1, y - 1));
            grad[std::size_t(y) * w + x] = d.pixel(x, y)[2] > float(s.blue_reset / 255.0) ? 0.0f : std::sqrt(gx * gx + gy * gy);
        }
    double best_t = -1, best_j = -1;
    for (double t = s.t_min; t <= s.t_max + 1e-9; t += s.t_step) {
        double m[2][10] = {};
        for (int x = 0; x < w; ++x) {
            int b = h;
            for (int y = 0; y < h; ++y)
                if (grad[std::size_t(y) * w + x] > t) { b = y; break; }
            for (int y = 0; y < h; ++y) {
                const float* p = d.pixel(x, y);
                const double r = 255.0 * p[0], gg = 255.0 * p[1], bb = 255.0 * p[2];
                double* k = m[y < b ? 0 : 1];
                k[0] += 1; k[1] += r; k[2] += gg; k[3] += bb;
                k[4] += r * r; k[5] += r * gg; k[6] += r * bb; k[7] += gg * gg; k[8] += gg * bb; k[9] += bb * bb;
            }
        }
        if (m[0][0] < 0.01 * w * h || m[1][0] < 0.01 * w * h) continue;
        double cov[2][9];
        for (int c = 0; c < 2; ++c) {
            const double n = m[c][0], mr = m[c][1] / n, mg = m[c][2] / n, mb = m[c][3] / n;
            const double v[9] = {m[c][4] / n - mr * mr, m[c][5] / n - mr * mg, m[c][6] / n - mr * mb,
                                 m[c][5] / n - mr * mg, m[c][7] / n - mg * mg, m[c][8] / n - mg * mb,
                                 m[c][6] / n - mr * mb, m[c][8] / n - mg * mb, m[c][9] / n - mb * mb};
            std::copy(v, v + 9, cov[c]);
        }
        const double j = border_energy(cov[0], cov[1], s.gamma);
        if (j > best_j) { best_j = j; best_t = t; }
    }
    return best_t;
}

}  // namespace

TEST_CASE("one-pass border sweep chooses the same threshold as a brute-force sweep", "[analysis][sky]") {
    // Random smooth-ish images (a sky gradient over a random skyline with clouds of mixed
    // blue), several seeds; both must pick the same t.
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        Rng rng(hash_key(seed, StageId::test, 7, 7, 0, 0));
        const double a = 20 + 20 * rng.uniform_double(), f = 0.02 + 0.05 * rng.uniform_double();
        ImageF img = test::synthetic_landscape(96, 72, [&](double x) { return a + 8 * std::sin(f * x); }, seed);
        SkySegmentSettings s;
        s.blue_reset = seed % 2 ? 128.0 : 256.0;  // with and without the reset
        const SkyBorder b = find_sky_border(img, s, ExecContext(ExecSettings{2, 16, 0}));
        REQUIRE(b.found);
        CHECK(b.threshold == Approx(brute_force_threshold(img, s)));
    }
}

TEST_CASE("sky border and mask of a synthetic landscape with a known skyline", "[analysis][sky]") {
    const int w = 320, h = 240;
    const auto skyline = [](double x) { return 110.0 + 25.0 * std::sin(x / 37.0) + 10.0 * std::sin(x / 11.0); };
    const ImageF img = test::synthetic_landscape(w, h, skyline);
    const ExecContext ctx(ExecSettings{2, 64, 0});
    SkySegmentSettings s;
    const SkyBorder b = find_sky_border(img, s, ctx);
    REQUIRE(b.found);
    std::vector<double> err;
    for (int x = 0; x < w; ++x) {
        const double truth = std::ceil(skyline(x + 0.5) - 0.5);  // first ground row
        err.push_back(std::fabs(b.rows[std::size_t(x)] - truth));
    }
    std::sort(err.begin(), err.end());
    INFO("median border error " << err[err.size() / 2] << " px, p95 " << err[err.size() * 95 / 100]);
    CHECK(err[err.size() / 2] <= 1.0);
    CHECK(err[err.size() * 95 / 100] <= 3.0);

    const Horizon hz = estimate_horizon(b, w, h, HorizonSettings{});
    ImageF mask, alpha;
    SkyStats st;
    build_sky_mask(img, b, hz, s, ctx, mask, alpha, st);
    double inter = 0, uni = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool truth = y + 0.5 < skyline(x + 0.5), got = mask.at(x, y, 0) > 0.5f;
            inter += truth && got;
            uni += truth || got;
            CHECK((alpha.at(x, y, 0) >= 0.0f && alpha.at(x, y, 0) <= 1.0f));
        }
    INFO("IoU " << inter / uni);
    CHECK(inter / uni >= 0.98);
    CHECK(st.status == "ok");
    // The soft alpha is 1 deep in the sky and 0 deep in the ground.
    CHECK(alpha.at(w / 2, 5, 0) > 0.99f);
    CHECK(alpha.at(w / 2, h - 5, 0) < 0.01f);
}

TEST_CASE("an image with no sky and an all-sky image are reported and give usable masks", "[analysis][sky]") {
    const ExecContext ctx;
    SkySegmentSettings s;
    for (const bool sky_only : {false, true}) {
        INFO((sky_only ? "all sky" : "no sky"));
        const ImageF img = test::synthetic_landscape(128, 96, [&](double) { return sky_only ? 1e9 : -1.0; });
        const SkyBorder b = find_sky_border(img, s, ctx);
        const Horizon hz = estimate_horizon(b, 128, 96, HorizonSettings{});
        ImageF mask, alpha;
        SkyStats st;
        build_sky_mask(img, b, hz, s, ctx, mask, alpha, st);
        CHECK(st.status == (sky_only ? "all_sky" : "no_sky"));
        CHECK(hz.method == (sky_only ? "sky_only" : "none"));
        REQUIRE(mask.width() == 128);
        CHECK(st.sky_fraction == Approx(sky_only ? 1.0 : 0.0).margin(0.02));
    }
}

TEST_CASE("sky mask: smooth dark cloud hanging in the sky is sky: foliage, wires and texture are not", "[analysis][sky]") {
    // A flat skyline at row 360 and four small things in the sky, none touching a side: a
    // smooth dark cloud base (the refinement's dark test cuts it out of the sky), a
    // dark-green blob, a dark blob with strong pixel texture, and a 2 px dark wire.
    const int w = 640, h = 480;
    ImageF img = test::synthetic_landscape(w, h, [](double) { return 360.0; });
    const auto disc = [](int x, int y, int cx, int cy, int r) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r; };
    for (int y = 0; y < 360; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            const float n = float(((x * 7 + y * 13) % 5) - 2);  // deterministic +-2 steps
            if (disc(x, y, 120, 140, 22)) {
                p[0] = 0.12f, p[1] = 0.10f, p[2] = 0.14f;                           // cloud base
            } else if (disc(x, y, 300, 140, 18)) {
                p[0] = 0.05f, p[1] = 0.16f, p[2] = 0.04f;                           // foliage
            } else if (disc(x, y, 460, 140, 18)) {
                const float v = 0.10f + 0.04f * n;                                   // textured
                p[0] = v, p[1] = v, p[2] = v;
            } else if (x > 80 && x < 560 && std::abs(y - (280 - (x - 80) / 8)) < 1) {
                p[0] = 0.05f, p[1] = 0.05f, p[2] = 0.05f;                           // wire
            }
        }
    const ExecContext ctx(ExecSettings{2, 64, 0});
    SkySegmentSettings s;
    SkyBorder b;  // the border an extension would give: the skyline everywhere
    b.rows.assign(std::size_t(w), 360);
    b.found = true;
    Horizon hz;
    hz.method = "line";
    hz.rho_px = 360 - 0.5 * h;
    hz.y_left_px = hz.y_right_px = 360;
    ImageF mask, alpha;
    SkyStats st;
    build_sky_mask(img, b, hz, s, ctx, mask, alpha, st);
    CHECK(st.refined_to_ground > 3000);  // the dark test cut out all four
    CHECK(mask.at(120, 140, 0) == 1.0f);  // the cloud base is sky again
    CHECK(mask.at(110, 130, 0) == 1.0f);
    CHECK(mask.at(300, 140, 0) == 0.0f);  // foliage stays ground
    CHECK(mask.at(460, 140, 0) == 0.0f);  // so does the textured blob
    int wire = 0;
    for (int x = 200; x < 520; x += 20) wire += mask.at(x, 280 - (x - 80) / 8, 0) == 0.0f;
    CHECK(wire == 16);                    // and the wire

    // Without refinement nothing was cut out, and nothing is filled.
    s.refine = false;
    build_sky_mask(img, b, hz, s, ctx, mask, alpha, st);
    CHECK(mask.at(120, 140, 0) == 1.0f);
}

TEST_CASE("sky border: bright hazy ground that the blue reset lets through is found by a second sweep", "[analysis][sky]") {
    // A smooth blue sky over the bottom 20 %: a textured bright haze (blue above 128 nearly
    // everywhere, so the paper's reset removes its gradients and the first sweep runs to the
    // bottom of every column).
    const int w = 320, h = 240, ground = 192;
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            const double n = test::pixel_noise(x, y, 5);
            if (y < ground) {
                p[0] = float(0.55 + 0.2 * y / h);
                p[1] = float(0.70 + 0.1 * y / h);
                p[2] = 0.95f;
            } else {
                p[0] = float(0.70 + 0.25 * n);
                p[1] = float(0.72 + 0.25 * n);
                p[2] = float(0.78 + 0.25 * n);
            }
        }
    const SkyBorder b = find_sky_border(img, SkySegmentSettings{}, ExecContext());
    REQUIRE(b.found);
    CHECK(b.reset_retried);
    int near = 0;
    for (int r : b.rows) near += std::abs(r - ground) <= 2;
    CHECK(near >= 0.95 * w);
    // Without the reset from the start the same split is found at once.
    SkySegmentSettings plain;
    plain.blue_reset = 256.0;
    const SkyBorder p = find_sky_border(img, plain, ExecContext());
    CHECK(p.found);
    CHECK(!p.reset_retried);
    CHECK(p.rows == b.rows);
}

TEST_CASE("sky border: a calm lake that mirrors a tree line under an even fog is ground", "[analysis][sky]") {
    // Fog over a lake at dusk: the sky and the lake are equally smooth (grain alike), so the
    // sky is not smoother than the ground and the texture test alone called the photo all sky
    // (the shared fog dusk lake). The lake mirrors the tree line standing on its shore.
    const int w = 800, h = 600, shore = 375;
    const auto tree_top = [](int x) { return 45.0 * std::max(0.0, std::sin(x / 57.0)) + 15.0 * std::sin(x / 17.0) + 15.0; };
    const auto scene_above = [&](int x, int y, float* p) {  // y < shore
        if (shore - y <= tree_top(x)) {
            p[0] = 0.10f, p[1] = 0.12f, p[2] = 0.16f;
        } else {
            p[0] = float(0.30 + 0.15 * y / h), p[1] = float(0.40 + 0.12 * y / h), p[2] = 0.62f;
        }
    };
    for (const bool mirrored : {true, false}) {
        INFO((mirrored ? "lake mirrors the trees" : "no reflection"));
        ImageF img(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                float* p = img.pixel(x, y);
                if (y < shore) {
                    scene_above(x, y, p);
                } else if (mirrored) {
                    scene_above(x, std::max(0, 2 * shore - 1 - y), p);
                    for (int c = 0; c < 3; ++c) p[c] *= 0.6f;
                } else {
                    p[0] = 0.18f, p[1] = 0.24f, p[2] = 0.37f;
                }
                const float n = float(0.06 * (test::pixel_noise(x, y, 9) - 0.5));
                for (int c = 0; c < 3; ++c) p[c] = std::clamp(p[c] + n, 0.0f, 1.0f);
            }
        const SkyBorder b = find_sky_border(img, SkySegmentSettings{}, ExecContext());
        INFO("texture ratio " << b.texture_ratio << ", mirror score " << b.mirror_score);
        if (mirrored) {
            REQUIRE(b.found);
            CHECK(b.mirror_score >= SkySegmentSettings{}.min_mirror_score);
            int at_trees = 0;
            for (int x = 0; x < w; ++x) at_trees += std::abs(b.rows[std::size_t(x)] - (shore - tree_top(x))) <= 3.0;
            CHECK(at_trees >= 0.9 * w);
        } else {
            // The score is what tells them apart: without the reflection it stays low.
            CHECK(b.mirror_score < SkySegmentSettings{}.min_mirror_score);
        }
    }
}

TEST_CASE("sky mask: glare seen below a canopy joins the sky and a white tower does not", "[analysis][sky]") {
    // A blue sky over ground at row 400. Columns 100-399 are stopped at row 10 by a canopy of
    // dark branches (rows 10-79); below it the sun's glare, clipped white, runs on sideways
    // into the clipped glare of the open sky at x >= 400 (rows 80-299). At x 40-59 a white
    // tower, clipped too, stands from row 150 against the blue sky.
    const int w = 640, h = 480;
    ImageF img = test::synthetic_landscape(w, h, [](double) { return 400.0; });
    const auto set = [&](int x, int y, float r, float g, float b) {
        float* p = img.pixel(x, y);
        p[0] = r, p[1] = g, p[2] = b;
    };
    for (int y = 0; y < 400; ++y)
        for (int x = 0; x < w; ++x) {
            const float n = 0.01f * float(test::pixel_noise(x, y, 3));
            if (x >= 100 && x < 400 && y >= 10 && y < 80) {
                const float v = ((x / 3 + y / 3) % 2) ? 0.08f : 0.20f;  // branches
                set(x, y, v, 1.1f * v, 0.9f * v);
            } else if ((x >= 100 && x < 400 && y >= 80) || (x >= 400 && y >= 80 && y < 300)) {
                set(x, y, 0.975f + n, 0.99f, 0.99f);  // glare
            } else if (x >= 40 && x < 60 && y >= 150) {
                set(x, y, 0.98f, 0.98f, 0.98f);  // the tower
            } else {
                set(x, y, 0.35f + n, 0.55f + n, 0.90f + n);  // blue sky
            }
        }
    SkyBorder b;
    b.found = true;
    b.rows.assign(std::size_t(w), 400);
    for (int x = 100; x < 400; ++x) b.rows[std::size_t(x)] = 10;
    for (int x = 40; x < 60; ++x) b.rows[std::size_t(x)] = 150;
    Horizon hz;
    hz.method = "line";
    hz.rho_px = 400 - 0.5 * h;
    hz.y_left_px = hz.y_right_px = 400;
    const ExecContext ctx(ExecSettings{2, 64, 0});
    SkySegmentSettings s;
    ImageF mask, alpha;
    SkyStats st;
    build_sky_mask(img, b, hz, s, ctx, mask, alpha, st);
    int glare = 0, tower = 0, branches = 0;
    for (int y = 100; y < 380; y += 20)
        for (int x = 120; x < 400; x += 20) glare += mask.at(x, y, 0) == 1.0f;
    for (int y = 160; y < 380; y += 20) tower += mask.at(50, y, 0) == 1.0f;
    for (int x = 120; x < 400; x += 20) branches += mask.at(x, 40, 0) == 1.0f;
    CHECK(glare == 14 * 14);
    CHECK(tower == 0);
    CHECK(branches == 0);
    // Without the refinement the glare stays ground.
    s.refine = false;
    build_sky_mask(img, b, hz, s, ctx, mask, alpha, st);
    CHECK(mask.at(250, 200, 0) == 0.0f);
}
