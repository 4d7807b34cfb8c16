// HYTA cloud detection and the soft cloud mask.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <utility>

#include <sunshift/analysis/analyze.h>

using namespace sunshift;
using namespace sunshift::analysis;

namespace {

// An n x n sky whose pixel (x, y) has the red value and lambda_N that `at` gives (8-bit
// display values; blue from lambda_N, green between them).
ImageF sky_of(int n, const std::function<std::pair<double, double>(int, int)>& at) {
    ImageF img(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const auto [red, rn] = at(x, y);
            const double blue = std::min(255.0, red * (1 + rn) / (1 - rn));
            float* p = img.pixel(x, y);
            p[0] = float(std::round(red) / 255.0);
            p[1] = float(std::round(0.5 * (red + blue)) / 255.0);
            p[2] = float(std::round(blue) / 255.0);
        }
    return img;
}

}  // namespace

TEST_CASE("MCE threshold of a bimodal histogram falls between the modes", "[analysis][clouds]") {
    // Two Gaussian modes at bins 60 and 180 (widths 10): the threshold lies between them,
    // nearer the midpoint than either mode.
    std::vector<double> hist(256, 0.0);
    for (int i = 0; i < 256; ++i)
        hist[std::size_t(i)] = 1000 * std::exp(-0.5 * std::pow((i - 60) / 10.0, 2)) +
                               600 * std::exp(-0.5 * std::pow((i - 180) / 10.0, 2));
    const int k = mce_threshold_bin(hist);
    CHECK(k > 85);
    CHECK(k < 160);
    // Closed form check of the criterion: at the chosen k, eta is no larger than at k +- 10.
    const auto eta = [&](int t) {
        double n0 = 0, m0 = 0, n1 = 0, m1 = 0;
        for (int i = 0; i < 256; ++i) (i < t ? n0 : n1) += hist[std::size_t(i)], (i < t ? m0 : m1) += (i + 1) * hist[std::size_t(i)];
        return -m0 * std::log(m0 / n0) - m1 * std::log(m1 / n1);
    };
    CHECK(eta(k) <= eta(k - 10));
    CHECK(eta(k) <= eta(k + 10));
}

namespace {
// Sky of B/R lambda_N chosen per pixel: a clear blue sky, with a disc of grey-white cloud.
ImageF sky_with_cloud(bool with_cloud, double clear_rn) {
    ImageF img(64, 64, 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const bool cloud = with_cloud && std::hypot(x - 32.0, y - 32.0) < 14.0;
            // lambda = (1 + r_n) / (1 - r_n): blue = lambda * red.
            const double rn = cloud ? 0.02 : clear_rn + 0.005 * ((x * 7 + y * 3) % 5 - 2);
            const double red = cloud ? 200.0 : 80.0;
            const double blue = std::min(255.0, red * (1 + rn) / (1 - rn));
            float* p = img.pixel(x, y);
            p[0] = float(std::round(red) / 255.0);
            p[1] = float(std::round(0.5 * (red + blue)) / 255.0);
            p[2] = float(std::round(blue) / 255.0);
        }
    return img;
}
}  // namespace

TEST_CASE("HYTA switches between the fixed and the MCE threshold", "[analysis][clouds]") {
    const ImageF sky_mask(64, 64, 1, 1.0f);
    const ExecContext ctx;
    ImageF bin;
    // Clear sky only: std(lambda_N) is tiny -> unimodal, tau = 0.25, no clouds (lambda_N ~ 0.4).
    const CloudStats clear = detect_clouds(sky_with_cloud(false, 0.4), sky_mask, CloudSettings{}, ctx, bin);
    CHECK(clear.method == "unimodal");
    CHECK(clear.threshold == 0.25);
    CHECK(clear.ratio_std <= 0.03);
    CHECK(clear.cloud_fraction == 0.0);
    // Clear sky plus a grey cloud: bimodal -> MCE; the cloud disc is found.
    const CloudStats cloudy = detect_clouds(sky_with_cloud(true, 0.4), sky_mask, CloudSettings{}, ctx, bin);
    CHECK(cloudy.method == "mce");
    CHECK(cloudy.threshold > 0.02);
    CHECK(cloudy.threshold < 0.4);
    const double disc = M_PI * 14 * 14 / (64.0 * 64.0);
    CHECK(cloudy.cloud_fraction == Approx(disc).epsilon(0.1));
    CHECK(bin.at(32, 32, 0) == 1.0f);
    CHECK(bin.at(2, 2, 0) == 0.0f);
    // The flag wins.
    CloudSettings fixed;
    fixed.threshold = 0.5;
    const CloudStats all = detect_clouds(sky_with_cloud(true, 0.4), sky_mask, fixed, ctx, bin);
    CHECK(all.method == "flag");
    CHECK(all.cloud_fraction == 1.0);
}

TEST_CASE("HYTA: two shades of one blue are no cloud and a blue sky with white cloud still splits", "[analysis][clouds]") {
    // A fog lit unevenly at dusk: lambda_N from 0.30 at the top to 0.46 at the bottom (std
    // 0.046, over T_s): MCE splits it into two blues and called half of it cloud. Its "cloud"
    // class is blue on average, in a narrow histogram: unimodal, tau 0.25, no cloud.
    const int n = 64;
    const ImageF sky_mask(n, n, 1, 1.0f);
    const ExecContext ctx;
    const auto sky = [&](bool white_cloud) {
        return sky_of(n, [&](int x, int y) {
            const bool cloud = white_cloud && std::hypot(x - 32.0, y - 32.0) < 14.0;
            const double rn = cloud ? 0.02 : (white_cloud ? 0.55 : 0.30 + 0.16 * y / (n - 1));
            return std::pair{cloud ? 200.0 : 60.0, rn};
        });
    };
    ImageF bin;
    const CloudStats fog = detect_clouds(sky(false), sky_mask, CloudSettings{}, ctx, bin);
    INFO("fog: std " << fog.ratio_std << ", cloud class mean " << fog.cloud_class_mean);
    CHECK(fog.ratio_std > CloudSettings{}.unimodal_std);
    CHECK(fog.method == "unimodal_blue");
    CHECK(fog.cloud_class_mean > 0.25);
    CHECK(fog.cloud_fraction == 0.0);
    // The same test leaves a white cloud on a deep blue sky to MCE (a wide histogram).
    const CloudStats cumulus = detect_clouds(sky(true), sky_mask, CloudSettings{}, ctx, bin);
    INFO("cumulus: std " << cumulus.ratio_std << ", cloud class mean " << cumulus.cloud_class_mean);
    CHECK(cumulus.method == "mce");
    CHECK(cumulus.cloud_fraction == Approx(M_PI * 14 * 14 / double(n * n)).epsilon(0.1));
}

TEST_CASE("soft cloud mask: hard inside, zero far away, noisy soft edge, seeded", "[analysis][clouds][determinism]") {
    ImageF m(200, 200, 1, 0.0f);
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 200; ++x) m.at(x, y, 0) = std::hypot(x - 100.0, y - 100.0) < 50 ? 1.0f : 0.0f;
    const ImageF alpha(200, 200, 1, 1.0f);
    CloudSettings s;
    const ImageF a = soft_cloud_mask(m, alpha, s, ExecContext(ExecSettings{1, 64, 7}));
    const ImageF b = soft_cloud_mask(m, alpha, s, ExecContext(ExecSettings{2, 16, 7}));
    const ImageF c = soft_cloud_mask(m, alpha, s, ExecContext(ExecSettings{2, 64, 8}));
    CHECK(a == b);   // threads and tiles do not matter
    CHECK(!(a == c));  // the seed does
    CHECK(a.at(100, 100, 0) == Approx(1.0f).margin(1e-3));
    CHECK(a.at(2, 2, 0) == 0.0f);
    int soft = 0;
    for (float v : a.data()) {
        CHECK((v >= 0.0f && v <= 1.0f));
        soft += v > 0.05f && v < 0.95f;
    }
    CHECK(soft > 200);  // a real transition band, not a step
    // Multiplied by the sky alpha: no cloud on the ground.
    const ImageF none = soft_cloud_mask(m, ImageF(200, 200, 1, 0.0f), s, ExecContext());
    for (float v : none.data()) CHECK(v == 0.0f);
}

namespace {
// A clear blue sky with a smooth vertical gradient and mild noise (+-1 level), holding a
// disc of grey-blue cloud as blue as the sky (HYTA calls it clear) but textured: its grey
// jumps by +-12 levels from pixel to pixel (a counter hash, no RNG state).
// A smooth blue sky with a textured disc: a shaded grey-blue cloud (the sky's chromaticity,
// so HYTA calls it clear, a third darker) or, with `sky_coloured`, texture in the sky's own
// colour and brightness (JPEG blocking, cirrus too thin to matter).
ImageF sky_with_textured_cloud(bool sky_coloured = false) {
    ImageF img(160, 120, 3);
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x) {
            const unsigned hsh = (unsigned(x) * 73856093u) ^ (unsigned(y) * 19349663u);
            const double noise = double(hsh % 3) - 1.0;
            const bool cloud = std::hypot(x - 100.0, y - 50.0) < 22.0;
            const double texture = double(hsh % 25) - 12.0;
            const double base = 90.0 + 0.3 * y + (cloud ? texture - (sky_coloured ? 0.0 : 35.0) : noise);
            float* p = img.pixel(x, y);
            p[0] = float(std::round(base) / 255.0);
            p[1] = float(std::round(base * 1.3) / 255.0);
            p[2] = float(std::round(base * 1.9) / 255.0);
        }
    return img;
}
}  // namespace

TEST_CASE("texture correction: textured grey-blue cloud that HYTA calls clear becomes cloud", "[analysis][clouds]") {
    const ImageF img = sky_with_textured_cloud();
    const ImageF sky_mask(160, 120, 1, 1.0f);
    const ExecContext ctx;
    ImageF bin;
    CloudStats st = detect_clouds(img, sky_mask, CloudSettings{}, ctx, bin);
    int disc = 0, disc_cloud = 0, far = 0, far_cloud = 0;
    const auto count = [&](const ImageF& b) {
        disc = disc_cloud = far = far_cloud = 0;
        for (int y = 0; y < 120; ++y)
            for (int x = 0; x < 160; ++x) {
                const double d = std::hypot(x - 100.0, y - 50.0);
                if (d < 18.0) ++disc, disc_cloud += b.at(x, y, 0) > 0.5f;
                if (d > 30.0) ++far, far_cloud += b.at(x, y, 0) > 0.5f;
            }
    };
    count(bin);
    REQUIRE(disc_cloud < 0.05 * disc);  // HYTA alone: the blue cloud is "clear"
    ImageF corrected = bin;
    correct_clouds_by_texture(img, sky_mask, CloudSettings{}, ctx, corrected, st);
    CHECK(st.texture_applied);
    CHECK(st.clear_texture < 3.0);  // the smooth sky's floor (noise of +-1 level, gradient 0.3)
    count(corrected);
    CHECK(disc_cloud > 0.95 * disc);  // the textured disc is cloud
    CHECK(far_cloud < 0.01 * far);    // the smooth clear sky stays clear
    CHECK(st.to_cloud_px > 0);
    CHECK(st.cloud_fraction == Approx(double(st.to_cloud_px) / (160.0 * 120.0)).margin(1e-9));
    // Off by the flag; and with no clear reference (all cloud) nothing changes.
    CloudSettings off;
    off.texture = false;
    ImageF untouched = bin;
    CloudStats st2 = detect_clouds(img, sky_mask, CloudSettings{}, ctx, untouched);
    correct_clouds_by_texture(img, sky_mask, off, ctx, untouched, st2);
    CHECK(untouched == bin);
    CHECK(!st2.texture_applied);
    ImageF all(160, 120, 1, 1.0f);
    CloudStats st3;
    correct_clouds_by_texture(img, sky_mask, CloudSettings{}, ctx, all, st3);
    CHECK(!st3.texture_applied);
    for (float v : all.data()) REQUIRE(v == 1.0f);
}

TEST_CASE("texture correction: texture in the clear sky's own colour stays clear", "[analysis][clouds]") {
    // A cloud whitens the sky or shades it: a textured disc as saturated and as bright as the
    // sky around it is the sky's structure, not cloud.
    const ImageF img = sky_with_textured_cloud(true);
    const ImageF sky_mask(160, 120, 1, 1.0f);
    const ExecContext ctx;
    ImageF bin;
    CloudStats st = detect_clouds(img, sky_mask, CloudSettings{}, ctx, bin);
    correct_clouds_by_texture(img, sky_mask, CloudSettings{}, ctx, bin, st);
    CHECK(st.texture_applied);
    int disc = 0, disc_cloud = 0;
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x)
            if (std::hypot(x - 100.0, y - 50.0) < 18.0) ++disc, disc_cloud += bin.at(x, y, 0) > 0.5f;
    INFO(disc_cloud << " of " << disc << " disc pixels cloud");
    CHECK(disc_cloud < 0.2 * disc);  // only its darkest pixels (a shade)
}

namespace {
// A 200 x 120 sky, display-encoded, B / R 1.6 everywhere (HYTA: all clear). `kind`:
//  0: a smooth vertical gradient of blue 150 -> 210, and a smooth dark grey-blue cloud disc
//     (blue 60, as blue as the sky relative to red) with a sharp 2-pixel edge;
//  1: the same sky darkening smoothly from 210 to 40 (a twilight gradient of a larger
//     contrast, no edge);
//  2: a deep saturated blue (blue 120, R 40) with a whitish aureole (blue 240, R 200) in a
//     sharp-edged disc: the dark side is the more saturated one.
ImageF shade_sky(int kind) {
    ImageF img(200, 120, 3);
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 200; ++x) {
            double b = 150.0 + 0.5 * y, r = b / 1.6;
            const double d = std::hypot(x - 120.0, y - 60.0);
            const double in = std::clamp((30.0 - d) / 2.0 + 0.5, 0.0, 1.0);
            if (kind == 0) {
                b = (1 - in) * b + in * 60.0;
                r = b / 1.25;
            } else if (kind == 1) {
                b = 210.0 - 170.0 * x / 199.0;
                r = b / 1.6;
            } else {
                b = (1 - in) * 120.0 + in * 240.0;
                r = (1 - in) * 40.0 + in * 200.0;
            }
            float* p = img.pixel(x, y);
            p[0] = float(std::round(r) / 255.0);
            p[1] = float(std::round(0.5 * (r + b)) / 255.0);
            p[2] = float(std::round(b) / 255.0);
        }
    return img;
}
}  // namespace

TEST_CASE("shade correction: a dark cloud as blue as the sky becomes cloud and smooth or saturated dark sky does not", "[analysis][clouds]") {
    // The correction runs on what HYTA left clear: here all of the sky.
    const ImageF sky_mask(200, 120, 1, 1.0f);
    const ExecContext ctx;
    const auto cloud_in = [](const ImageF& b, bool inside) {
        int n = 0, c = 0;
        for (int y = 0; y < 120; ++y)
            for (int x = 0; x < 200; ++x) {
                const double d = std::hypot(x - 120.0, y - 60.0);
                if (inside ? d < 26.0 : d > 34.0) ++n, c += b.at(x, y, 0) > 0.5f;
            }
        return double(c) / n;
    };
    // 0: the disc becomes cloud and nothing else does.
    ImageF img = shade_sky(0), bin(200, 120, 1, 0.0f);
    CloudStats st;
    correct_clouds_by_shade(img, sky_mask, CloudSettings{}, ctx, bin, st);
    CHECK(st.shade_applied);
    CHECK(st.shade_contrast > 2.5);
    CHECK(st.shade_edge > 4.0);
    CHECK(cloud_in(bin, true) > 0.99);
    CHECK(cloud_in(bin, false) < 0.01);
    CHECK(st.shade_to_cloud_px > 0);
    CHECK(st.cloud_fraction == Approx(double(st.shade_to_cloud_px) / (200.0 * 120.0)).margin(1e-9));
    // Off by the flag; nothing to do in an all-cloud sky.
    CloudSettings off;
    off.shade = false;
    ImageF untouched(200, 120, 1, 0.0f);
    CloudStats st_off;
    correct_clouds_by_shade(img, sky_mask, off, ctx, untouched, st_off);
    CHECK(!st_off.shade_applied);
    CHECK(cloud_in(untouched, true) == 0.0);
    ImageF all(200, 120, 1, 1.0f);
    CloudStats st_all;
    correct_clouds_by_shade(img, sky_mask, CloudSettings{}, ctx, all, st_all);
    CHECK(!st_all.shade_applied);
    // 1 and 2: as large a contrast, but smooth, or dark only by being deeper blue: unchanged.
    for (int kind : {1, 2}) {
        INFO("kind " << kind);
        img = shade_sky(kind);
        ImageF b(200, 120, 1, 0.0f);
        CloudStats s2;
        correct_clouds_by_shade(img, sky_mask, CloudSettings{}, ctx, b, s2);
        CHECK(s2.shade_contrast > 2.5);
        CHECK(!s2.shade_applied);
        CHECK(cloud_in(b, true) == 0.0);
        CHECK(cloud_in(b, false) == 0.0);
    }
}

TEST_CASE("HYTA: a twilight sky that is one smooth gradient is no cloud and a cloud in it still is", "[analysis][clouds]") {
    // lambda_N falls from 0.35 at the top to -0.05 at the bottom (the pink belt), a little
    // pinker to the right: MCE splits it at its middle, a slab of "cloud" with a contour for an
    // edge. A quadratic explains it whole (R^2 about 1): no cloud. A small white cloud high in
    // it (0.3 % of the sky) stays cloud (below the fitted surface by 0.3); a large one (10 %)
    // breaks the fit and goes to MCE.
    const int n = 128;
    const ImageF sky_mask(n, n, 1, 1.0f);
    const ExecContext ctx;
    const auto sky = [&](double cloud_radius) {
        return sky_of(n, [&](int x, int y) {
            const double u = double(x) / (n - 1), v = double(y) / (n - 1);
            const bool cloud = std::hypot(x - 40.0, y - 30.0) < cloud_radius;
            return std::pair{cloud ? 230.0 : 90.0 + 80.0 * v, cloud ? 0.0 : 0.35 - 0.40 * v - 0.05 * u};
        });
    };
    ImageF bin;
    const CloudStats twilight = detect_clouds(sky(0.0), sky_mask, CloudSettings{}, ctx, bin);
    INFO("twilight: std " << twilight.ratio_std << ", R^2 " << twilight.gradient_r2);
    CHECK(twilight.method == "smooth_gradient");
    CHECK(twilight.gradient_r2 > 0.99);
    CHECK(twilight.cloud_fraction < 0.001);
    // MCE alone would have called a large part of it cloud.
    CloudSettings plain;
    plain.smooth_sky_r2 = 1.01;  // never
    const CloudStats split = detect_clouds(sky(0.0), sky_mask, plain, ctx, bin);
    CHECK(split.method == "mce");
    CHECK(split.cloud_fraction > 0.2);

    const CloudStats small = detect_clouds(sky(4.0), sky_mask, CloudSettings{}, ctx, bin);
    INFO("small cloud: R^2 " << small.gradient_r2);
    CHECK(small.method == "smooth_gradient");
    CHECK(bin.at(40, 30, 0) == 1.0f);
    CHECK(small.cloud_fraction == Approx(M_PI * 4 * 4 / double(n * n)).epsilon(0.35));
    const CloudStats large = detect_clouds(sky(23.0), sky_mask, CloudSettings{}, ctx, bin);
    INFO("large cloud: R^2 " << large.gradient_r2);
    CHECK(large.method == "mce");
    CHECK(large.gradient_r2 < 0.97);
    CHECK(bin.at(40, 30, 0) == 1.0f);
}
