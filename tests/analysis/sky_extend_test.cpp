// Extension of the sky border through smooth cloud (sky_extend.cpp) on synthetic scenes
// whose truth is known: a grey cloud deck that stops Shen & Wang's sweep (also with dark
// blobs that stop some of the walks), and a smooth lake under a thin shore that must stay
// ground (and a reflection the sweep took, cut back).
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

void set(ImageF& img, int x, int y, double r, double g, double b) {
    float* p = img.pixel(x, y);
    p[0] = float(std::clamp(r, 0.0, 1.0));
    p[1] = float(std::clamp(g, 0.0, 1.0));
    p[2] = float(std::clamp(b, 0.0, 1.0));
}

// Bright blue sky, then from a wavy line near row 25 down to a wavy skyline a smooth grey
// cloud deck (blue well below 128, so the paper's blue reset does not let the sweep through
// its edge, and its top edge is stronger than any gradient of the ground), then a textured
// ground. The sweep's sky is ~10 % of the image, so its horizon is not trusted.
double skyline(double x) { return 150.0 + 12.0 * std::sin(x / 23.0); }
double deck_top(double x) { return 25.0 + 6.0 * std::sin(x / 17.0); }

ImageF cloud_deck(int w, int h) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double n = noise(x, y, 7);
            if (y + 0.5 >= skyline(x + 0.5))
                set(img, x, y, 0.30 + 0.25 * n, 0.32 + 0.25 * n, 0.12 + 0.10 * n);
            else if (y + 0.5 >= deck_top(x + 0.5))
                set(img, x, y, 0.31 + 0.004 * n, 0.31 + 0.004 * n, 0.33 + 0.004 * n);
            else
                set(img, x, y, 0.45 + 0.2 * y / h + 0.004 * n, 0.62 + 0.1 * y / h + 0.004 * n, 0.95 + 0.004 * n);
        }
    return img;
}

}  // namespace

TEST_CASE("sky extension: a grey cloud deck that stops the sweep joins the sky", "[analysis][sky]") {
    const int w = 320, h = 240;
    const ImageF img = cloud_deck(w, h);
    const ExecContext ctx(ExecSettings{2, 64, 0});
    SkySegmentSettings s;
    const SkyBorder sweep = find_sky_border(img, s, ctx);
    std::vector<int> rows = sweep.rows;
    std::nth_element(rows.begin(), rows.begin() + w / 2, rows.end());
    INFO("sweep border median row " << rows[std::size_t(w / 2)]);
    REQUIRE(rows[std::size_t(w / 2)] <= 32);  // the case this is for: stopped at the deck's top

    const Horizon hz = estimate_horizon(sweep, w, h, HorizonSettings{});
    const SkyBorder ext = extend_sky_border(img, sweep, hz, s, 35.0, ctx);
    CHECK(ext.extended_px > 0);
    int close = 0, deep = 0;
    for (int x = 0; x < w; ++x) {
        const double truth = std::ceil(skyline(x + 0.5) - 0.5);
        close += std::fabs(ext.rows[std::size_t(x)] - truth) <= 3.0;
        deep += ext.rows[std::size_t(x)] > truth + 3.0;
    }
    INFO(close << " of " << w << " columns within 3 px of the skyline, " << deep << " below it");
    CHECK(close >= 0.9 * w);
    CHECK(deep == 0);  // never into the textured ground

    // Switched off, the border is the sweep's.
    s.extend = false;
    CHECK(extend_sky_border(img, sweep, hz, s, 35.0, ctx).rows == sweep.rows);
}

TEST_CASE("sky extension: a smooth lake under a thin shore stays ground: a reflection is cut", "[analysis][sky]") {
    // Sky above row 200, a 3-row dark textured shore, then a lake mirroring the sky's
    // gradient (as smooth as the sky) down to the bottom.
    const int w = 480, h = 480, shore = 200;
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double n = noise(x, y, 11);
            if (y >= shore && y < shore + 3) {
                set(img, x, y, 0.15 + 0.3 * n, 0.15 + 0.3 * n, 0.12 + 0.2 * n);
            } else {
                const double t = y < shore ? double(y) / shore : double(2 * shore + 3 - y) / shore;
                const double k = y < shore ? 1.0 : 0.8;  // water reflects a little less
                set(img, x, y, k * (0.55 + 0.3 * t) + 0.004 * n, k * (0.45 + 0.2 * t) + 0.004 * n,
                    k * (0.80 - 0.1 * t) + 0.004 * n);
            }
        }
    const ExecContext ctx;
    SkySegmentSettings s;
    SkyBorder border;
    border.rows.assign(std::size_t(w), shore);
    border.found = true;
    const Horizon none;  // untrusted: only the shore can stop the walks

    const SkyBorder ext = extend_sky_border(img, border, none, s, 35.0, ctx);
    INFO("shore line crossed by " << ext.barrier_votes << " cell columns");
    CHECK(ext.barrier_votes > 0);
    REQUIRE(ext.barrier.size() == std::size_t(w));
    int max_row = 0;
    for (int x = 0; x < w; ++x) {
        max_row = std::max(max_row, ext.rows[std::size_t(x)]);
        CHECK(std::abs(ext.barrier[std::size_t(x)] - shore) <= 4);
    }
    CHECK(max_row <= shore + 4);
    CHECK(ext.cut_px == 0);

    // The sweep leaked into the lake in a fifth of the columns: cut back to the shore.
    SkyBorder leaky = border;
    for (int x = 0; x < w; x += 5) leaky.rows[std::size_t(x)] = 440;
    const SkyBorder cut = extend_sky_border(img, leaky, none, s, 35.0, ctx);
    CHECK(cut.cut_px > 0);
    int worst = 0;
    for (int x = 0; x < w; ++x) worst = std::max(worst, cut.rows[std::size_t(x)]);
    CHECK(worst <= shore + 4);
}

TEST_CASE("sky extension: columns a dark cloud stops between walking columns are filled", "[analysis][sky]") {
    // The grey deck with three dark smooth blobs under its top edge (darker than 45 % of the
    // sky: a silhouette to the walk, and longer than its gap), 10 px wide (3 % of the width): each stops the
    // walks of its columns, and the 2 % median keeps the stop.
    const int w = 320, h = 240;
    ImageF img = cloud_deck(w, h);
    const int blobs[3] = {60, 150, 250};
    const auto in_blob = [&](int x, int y) {
        for (int b : blobs)
            if (x >= b && x < b + 10 && y >= deck_top(x + 0.5) + 4 && y < deck_top(x + 0.5) + 34) return true;
        return false;
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (in_blob(x, y)) set(img, x, y, 0.12, 0.11, 0.12);
    const ExecContext ctx(ExecSettings{2, 64, 0});
    SkySegmentSettings s;
    const SkyBorder sweep = find_sky_border(img, s, ctx);
    const Horizon hz = estimate_horizon(sweep, w, h, HorizonSettings{});
    const SkyBorder ext = extend_sky_border(img, sweep, hz, s, 35.0, ctx);
    int close = 0, deep = 0, n = 0;
    for (int b : blobs)
        for (int x = b; x < b + 10; ++x, ++n) {
            const double truth = std::ceil(skyline(x + 0.5) - 0.5);
            close += std::fabs(ext.rows[std::size_t(x)] - truth) <= 3.0;
            deep += ext.rows[std::size_t(x)] > truth + 3.0;
        }
    INFO(close << " of " << n << " blob columns reach the skyline within 3 px, " << deep << " below it");
    CHECK(close >= 0.9 * n);
    CHECK(deep == 0);
}

namespace {

// A dusk sky of dark cumulus only: a smooth grey-blue sky above row ~70, below it dark smooth
// cloud banks (a silhouette to the walks: darker than 45 % of the sky) down to the bottom,
// with gaps of clear sky brighter than the sky above (it brightens toward the horizon) and
// warm sunlit tops when `lit` is set. Without them the banks are a smooth dark ground (fog
// over dark water, a dusk silhouette) and stay ground. The noise grows with the value, as
// in a JPEG, whose dark areas are the flattest.
ImageF dusk_banks(int w, int h, bool lit) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = 0.012 * noise(x, y, 13);
            const double t = double(y) / h;
            const double sky[3] = {0.30 + 0.25 * t, 0.33 + 0.25 * t, 0.42 + 0.2 * t};
            const double top = 70.0 + 8.0 * std::sin(x / 19.0);
            // Cloud density: 1 inside the banks, falling to 0 in the gaps over a few pixels.
            double d = 0.0;
            if (y >= top) {
                const double field = std::sin(x / 23.0) * std::cos(y / 17.0) + 0.6 * std::sin((x + 2 * y) / 31.0);
                d = lit ? std::clamp(0.5 + 6.0 * (0.8 - field), 0.0, 1.0) : 1.0;
                d = std::min(d, std::clamp((y - top) / 4.0, 0.0, 1.0) + (lit ? 0.0 : 1.0));
            }
            double c[3] = {0.10, 0.10, 0.13};
            if (lit && d > 0.5 && std::sin(x / 29.0 + y / 41.0) > 0.8) {  // warm lit tops
                c[0] = 0.75;
                c[1] = 0.52;
                c[2] = 0.40;
            }
            const double rgb[3] = {sky[0] + d * (c[0] - sky[0]), sky[1] + d * (c[1] - sky[1]),
                                   sky[2] + d * (c[2] - sky[2])};
            const double n = v * (rgb[0] + rgb[1] + rgb[2]) / 3.0;
            set(img, x, y, rgb[0] + n, rgb[1] + n, rgb[2] + n);
        }
    return img;
}

}  // namespace

TEST_CASE("sky extension: a dusk sky of dark cumulus is all sky but a smooth dark ground stays ground", "[analysis][sky]") {
    const int w = 320, h = 240;
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const SkySegmentSettings s;
    const auto extended = [&](const ImageF& img) {
        const SkyBorder sweep = find_sky_border(img, s, ctx);
        return extend_sky_border(img, sweep, estimate_horizon(sweep, w, h, HorizonSettings{}), s, 35.0, ctx);
    };
    const auto open_columns = [&](const SkyBorder& b) {
        int n = 0;
        for (int r : b.rows) n += r >= h;
        return n;
    };
    const SkyBorder banks = extended(dusk_banks(w, h, true));
    INFO(open_columns(banks) << " of " << w << " columns sky to the bottom");
    CHECK(banks.cloud_below);
    CHECK(open_columns(banks) >= 0.98 * w);

    // The sweep calls the banks alone all sky or none (no smooth sky above a textured ground):
    // the extension is given their top edge as the border, and no horizon.
    const ImageF dark = dusk_banks(w, h, false);
    SkyBorder edge;
    for (int x = 0; x < w; ++x) edge.rows.push_back(int(std::ceil(70.0 + 8.0 * std::sin((x + 0.5) / 19.0))));
    edge.found = true;
    const SkyBorder ground = extend_sky_border(dark, edge, Horizon{}, s, 35.0, ctx);
    CHECK(!ground.cloud_below);
    int max_row = 0;
    for (int r : ground.rows) max_row = std::max(max_row, r);
    CHECK(max_row <= 70 + 8 + 4);  // the banks' top edge
    // Given the same top edge, the lit banks are cloud again.
    CHECK(extend_sky_border(dusk_banks(w, h, true), edge, Horizon{}, s, 35.0, ctx).cloud_below);
}

TEST_CASE("sky extension: a reflection below a thick textured horizon band is cut back to it", "[analysis][sky]") {
    // As the lake above, but the shore is a band of distant trees and their reflection 20 rows
    // high (more than the walks' gap: no walk crosses it, so no line is crossed) and the
    // sweep ran through it into the lake in a fifth of the columns.
    const int w = 480, h = 480, shore = 200, band = 20;
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double n = noise(x, y, 17);
            if (y >= shore && y < shore + band) {
                set(img, x, y, 0.15 + 0.3 * n, 0.15 + 0.3 * n, 0.12 + 0.2 * n);
            } else {
                const double t = y < shore ? double(y) / shore : double(2 * shore + band - y) / shore;
                const double k = y < shore ? 1.0 : 0.8;
                set(img, x, y, k * (0.55 + 0.3 * t) + 0.004 * n, k * (0.45 + 0.2 * t) + 0.004 * n,
                    k * (0.80 - 0.1 * t) + 0.004 * n);
            }
        }
    const ExecContext ctx;
    const SkySegmentSettings s;
    SkyBorder border;
    border.rows.assign(std::size_t(w), shore);
    border.found = true;
    const Horizon none;

    // No reflection: the line where the walks stop is where the ground begins, not a shore.
    const SkyBorder plain = extend_sky_border(img, border, none, s, 35.0, ctx);
    CHECK(plain.barrier_votes == 0);
    CHECK(plain.cut_px == 0);

    SkyBorder leaky = border;
    for (int x = 0; x < w; x += 5) leaky.rows[std::size_t(x)] = 440;
    const SkyBorder cut = extend_sky_border(img, leaky, none, s, 35.0, ctx);
    INFO("stop line of " << cut.barrier_votes << " cell columns");
    CHECK(cut.barrier_votes >= 0.4 * w);
    CHECK(cut.cut_px > 0);
    int worst = 0;
    for (int x = 0; x < w; ++x) worst = std::max(worst, cut.rows[std::size_t(x)]);
    CHECK(worst <= shore + 4);
}

TEST_CASE("sky extension: a storm deck darkening toward the frame's side is sky but a silhouette is not", "[analysis][sky]") {
    // A smooth sky that darkens from 0.75 at the right to 0.12 at the left (far darker than
    // 45 % of its median: a silhouette to a walk that ignored how it got there), above a
    // textured ground from row 150. The border is given: row 4 everywhere.
    const int w = 320, h = 240, skyline = 150;
    int wall_width = w / 4;
    const auto deck = [&](bool block) {
        ImageF img(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double n = noise(x, y, 19);
                if (y >= skyline) {
                    set(img, x, y, 0.30 + 0.25 * n, 0.32 + 0.25 * n, 0.12 + 0.10 * n);
                } else if (block && x < wall_width) {
                    set(img, x, y, 0.10 + 0.004 * n, 0.10 + 0.004 * n, 0.11 + 0.004 * n);  // a dark wall
                } else {
                    const double v = 0.12 + 0.63 * double(x) / w + 0.0005 * y;
                    set(img, x, y, 0.85 * v + 0.004 * n, 0.9 * v + 0.004 * n, v + 0.004 * n);
                }
            }
        return img;
    };
    const ExecContext ctx;
    const SkySegmentSettings s;
    SkyBorder border;
    border.rows.assign(std::size_t(w), 4);
    border.found = true;
    const Horizon none;
    const SkyBorder storm = extend_sky_border(deck(false), border, none, s, 35.0, ctx);
    int reached = 0;
    for (int x = 0; x < w; ++x) reached += std::abs(storm.rows[std::size_t(x)] - skyline) <= 3;
    INFO(reached << " of " << w << " columns reach the skyline");
    CHECK(reached >= 0.95 * w);

    // A dark wall at the left, from the top of the frame (the sweep found no sky there), meets
    // the sky at an edge: it stays ground.
    SkyBorder walled = border;
    for (int x = 0; x < w / 4; ++x) walled.rows[std::size_t(x)] = 0;
    const SkyBorder wall = extend_sky_border(deck(true), walled, none, s, 35.0, ctx);
    int max_row = 0;
    for (int x = 0; x < w / 4 - 2; ++x) max_row = std::max(max_row, wall.rows[std::size_t(x)]);
    CHECK(max_row == 0);

    // A strip at the left side where the sweep found no sky, 1/16 of the width: no walk
    // starts there, and no column beyond the side closes a dip. Over the deck it meets its
    // neighbour without a seam and is filled; a dark wall of that width stays ground.
    SkyBorder strip = border;
    for (int x = 0; x < w / 16; ++x) strip.rows[std::size_t(x)] = 0;
    const SkyBorder filled = extend_sky_border(deck(false), strip, none, s, 35.0, ctx);
    int shallow = 0;
    for (int x = 0; x < w / 16; ++x) shallow += filled.rows[std::size_t(x)] < skyline - 3;
    CHECK(shallow == 0);
    wall_width = w / 16;
    const SkyBorder narrow = extend_sky_border(deck(true), strip, none, s, 35.0, ctx);
    max_row = 0;
    for (int x = 0; x < w / 16 - 2; ++x) max_row = std::max(max_row, narrow.rows[std::size_t(x)]);
    CHECK(max_row == 0);
}

TEST_CASE("sky extension: over a black silhouette a textured dark cloud deck is all sky", "[analysis][sky]") {
    // A blue sky (down to a wavy edge near row 30), a dark deck textured at the pixel scale (luminance 0.12-0.32,
    // as a storm or sunset deck measures in a small photo) down to a level ridge at row 180,
    // and below it a black ground (0.01): texture cannot tell the deck from a ground that
    // is smoother still, darkness can. With the ground at 0.12 instead (dark, not black: its
    // 90th percentile over 8 % of the sky's median) the deck stops the walks, as before.
    const int w = 320, h = 240;
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const SkySegmentSettings s;
    const auto scene = [&](double ground) {
        ImageF img(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double n = noise(x, y, 11);
                if (y >= 180)
                    set(img, x, y, ground + 0.005 * n, ground + 0.005 * n, ground + 0.005 * n);
                else if (y + 0.5 >= 30.0 + 6.0 * std::sin((x + 0.5) / 17.0))
                    set(img, x, y, 0.24 + 0.10 * n, 0.20 + 0.10 * n, 0.22 + 0.10 * n);
                else
                    set(img, x, y, 0.35 + 0.004 * n, 0.55 + 0.004 * n, 0.95 + 0.004 * n);
            }
        return img;
    };
    const auto extended = [&](const ImageF& img) {
        const SkyBorder sweep = find_sky_border(img, s, ctx);
        return extend_sky_border(img, sweep, estimate_horizon(sweep, w, h, HorizonSettings{}), s, 35.0, ctx);
    };
    const SkyBorder black = extended(scene(0.01));
    CHECK(black.silhouette_ground);
    int at_ridge = 0;
    for (int r : black.rows) at_ridge += std::abs(r - 180) <= 2;
    INFO(at_ridge << " of " << w << " columns end at the ridge; column 100 at " << black.rows[100] << ", column 5 at " << black.rows[5]);
    CHECK(at_ridge >= 0.98 * w);
    const SkyBorder grey = extended(scene(0.12));
    CHECK(!grey.silhouette_ground);
    int max_row = 0;
    for (int r : grey.rows) max_row = std::max(max_row, r);
    CHECK(max_row < 170);
}

TEST_CASE("sky extension: a roof's dark trim ends the walk into the wall below it but a wire over one sky does not", "[analysis][sky]") {
    // An overcast sky (0.50, 0.50, 0.52) over a textured ground from row 170. In the middle
    // third a gable: a 3-pixel dark trim (0.30) at row 100, below it a smooth shaded wall
    // (0.46, 0.44, 0.37), as smooth as the sky and brighter than a silhouette, down to the
    // ground. The sweep stopped on the trim there and reached the ground elsewhere. A wire
    // variant: the same trim with the sky itself below it.
    const int w = 360, h = 240, ground = 170, trim = 100;
    const auto scene = [&](bool wall) {
        ImageF img(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double n = noise(x, y, 23);
                const bool middle = x >= w / 3 && x < 2 * w / 3;
                if (y >= ground)
                    set(img, x, y, 0.30 + 0.25 * n, 0.32 + 0.25 * n, 0.12 + 0.10 * n);
                else if (middle && y >= trim && y < trim + 3)
                    set(img, x, y, 0.30 + 0.004 * n, 0.30 + 0.004 * n, 0.31 + 0.004 * n);
                else if (middle && y >= trim + 3 && wall)
                    set(img, x, y, 0.46 + 0.004 * n, 0.44 + 0.004 * n, 0.37 + 0.004 * n);
                else
                    set(img, x, y, 0.50 + 0.004 * n, 0.50 + 0.004 * n, 0.52 + 0.004 * n);
            }
        return img;
    };
    SkyBorder border;
    border.rows.assign(std::size_t(w), ground);
    for (int x = w / 3; x < 2 * w / 3; ++x) border.rows[std::size_t(x)] = trim;
    border.found = true;
    const Horizon none;
    const SkySegmentSettings s;
    const ExecContext ctx;
    const auto deep_middle = [&](const SkyBorder& b) {
        int deep = 0;
        for (int x = w / 3 + 4; x < 2 * w / 3 - 4; ++x) deep += b.rows[std::size_t(x)] > trim + 10;
        return deep;
    };
    const SkyBorder gable = extend_sky_border(scene(true), border, none, s, 35.0, ctx);
    const SkyBorder wire = extend_sky_border(scene(false), border, none, s, 35.0, ctx);
    const int n = w / 3 - 8;
    INFO("middle columns walked past the line: " << deep_middle(gable) << " (wall), " << deep_middle(wire)
                                                  << " (wire) of " << n);
    CHECK(deep_middle(gable) == 0);
    CHECK(deep_middle(wire) >= 0.9 * n);
}
