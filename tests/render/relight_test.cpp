// The relit photograph: identity at the original sun, monotone darkening and reddening as
// the sun sets, sideways moves, occlusion of the disc, colour transfer and blending in
// closed form, the Hunt effect, determinism.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imageio.h>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/color.h>
#include <sunshift/core/rng.h>
#include <sunshift/io/image_io.h>
#include <sunshift/post/tonemap.h>
#include <sunshift/render/relight.h>

#include "imaging/filters.h"
#include "imaging/pyramid.h"
#include "render/plan/plan.h"
#include "atmosphere/atmosphere_fixture.h"
#include "support/image_compare.h"
#include "render/render_fixture.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::render;
using sunshift::test::downsized_photo;
using sunshift::test::palm_island;
using sunshift::test::Photo;
using sunshift::test::psnr;
using sunshift::test::render_at;
using sunshift::test::sun_at;

namespace {

double mean_luminance(const ImageF& img, const ImageF& alpha, bool sky) {
    double s = 0, n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if ((alpha.at(x, y, 0) > 0.5f) == sky) {
                s += luminance(img.pixel(x, y));
                n += 1;
            }
    return s / n;
}

double red_over_blue(const ImageF& img, const ImageF& alpha) {
    double r = 0, b = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if (alpha.at(x, y, 0) > 0.5f) {
                r += img.at(x, y, 0);
                b += img.at(x, y, 2);
            }
    return r / b;
}

}  // namespace

namespace {
// The photo relit with the sun at camera-relative elevation and azimuth (degrees).
Frame render_with_sun_at(const Photo& p, double elevation_deg, double azimuth_deg) {
    RelightSettings s;
    s.sun.placement = SunPlacement::angles;
    s.sun.elevation_deg = elevation_deg;
    s.sun.azimuth_deg = azimuth_deg;
    return render_at(p, s);
}
}  // namespace

TEST_CASE("a black-and-white photo relights to black and white", "[render]") {
    const Photo grey = downsized_photo("grayscale_fog_pier_01.jpg");
    RelightSettings s;
    s.sun.placement = SunPlacement::angles;
    s.sun.elevation_deg = 1.0;
    s.sun.azimuth_deg = 5.0;
    const Frame f = render_at(grey, s);
    for (const ImageF* im : {&f.image, &f.hdr})
        for (int y = 0; y < im->height(); ++y)
            for (int x = 0; x < im->width(); ++x) {
                const float* o = im->pixel(x, y);
                REQUIRE(o[0] == o[1]);
                REQUIRE(o[1] == o[2]);
            }
    // A colour photo keeps its colour (a sunset sky is not grey).
    const Frame c = render_at(palm_island(), s);
    CHECK(red_over_blue(c.image, palm_island().scene.sky_alpha) > 1.05);
}

TEST_CASE("relight at the original sun position reproduces the photo", "[render]") {
    const Photo& p = palm_island();
    const Frame f = render_at(p, RelightSettings{});
    CHECK(f.transfer_t == 0.0);
    const double fg = psnr(f.image, p.img.rgb, p.scene.sky_alpha, false);
    const double sky = psnr(f.image, p.img.rgb, p.scene.sky_alpha, true);
    INFO("PSNR foreground " << fg << " dB, sky " << sky << " dB");
    CHECK(fg >= 35.0);
    CHECK(sky >= 28.0);
}

TEST_CASE("a setting sun darkens the foreground and reddens the sky, monotonically", "[render]") {
    const Photo& p = palm_island();
    // Monotone down to the horizon; after sunset (-2 deg) the sky turns bluer again (ozone,
    // as in real twilight) but stays redder than at 50 degrees, and the ground keeps darkening.
    // The photo's clouds are removed: its cumulus reach down to 2 degrees above the sea, and
    // a sun behind them at 6 degrees lights the ground less than one below them at 2 (a cloud
    // over the sun dims the foreground's light: clouds_test), which is no fault of the atmosphere.
    double last_fg = 1e9, last_rb = 0.0, noon_rb = 0.0;
    for (const double el : {50.0, 30.0, 15.0, 6.0, 2.0, 0.0, -2.0}) {
        RelightSettings s;
        s.clouds.mode = "remove";
        s.sun.placement = SunPlacement::angles;
        s.sun.elevation_deg = el;
        s.sun.azimuth_deg = 10.0;
        const Frame f = render_at(p, s);
        const double fg = mean_luminance(f.hdr, p.scene.sky_alpha, false);
        const double rb = red_over_blue(f.aovs.at("sky"), p.scene.sky_alpha);
        INFO("elevation " << el << ": foreground " << fg << ", sky R/B " << rb);
        CHECK(fg <= last_fg * 1.0001);
        if (el >= 0.0) CHECK(rb >= last_rb * 0.9999);
        if (el == 50.0) noon_rb = rb;
        if (el < 0.0) CHECK(rb > 1.3 * noon_rb);
        last_fg = fg;
        last_rb = rb;
    }
}

TEST_CASE("moving the sun sideways at constant elevation changes the foreground little", "[render]") {
    const Photo& p = palm_island();
    RelightSettings s;
    s.sun.placement = SunPlacement::angles;
    s.sun.elevation_deg = 30.0;
    std::vector<std::array<double, 3>> chroma;
    for (const double az : {-40.0, 0.0, 40.0, 120.0}) {
        s.sun.azimuth_deg = az;
        const Frame f = render_at(p, s);
        double m[3] = {0, 0, 0};
        for (int y = 0; y < f.hdr.height(); ++y)
            for (int x = 0; x < f.hdr.width(); ++x)
                if (p.scene.sky_alpha.at(x, y, 0) < 0.5f)
                    for (int c = 0; c < 3; ++c) m[c] += f.hdr.at(x, y, c);
        const double sum = m[0] + m[1] + m[2];
        chroma.push_back({m[0] / sum, m[1] / sum, m[2] / sum});
    }
    for (const auto& c : chroma) {
        INFO("r g b fractions " << c[0] << " " << c[1] << " " << c[2] << " vs " << chroma[0][0] << " "
                                << chroma[0][1] << " " << chroma[0][2]);
        for (int k = 0; k < 3; ++k) CHECK(std::fabs(c[std::size_t(k)] - chroma[0][std::size_t(k)]) < 0.03);
    }
}

TEST_CASE("a sun moved behind the foreground shows no disc", "[render]") {
    const Photo& p = palm_island();
    RelightSettings s;
    s.sun.placement = SunPlacement::pixel;
    s.sun.x_px = 200;  // on the sea, below the horizon
    s.sun.y_px = 450;
    const Frame f = render_at(p, s);
    CHECK(f.sun_visible == 0.0);
    CHECK(f.sun_elevation_deg < 0.0);
    for (float v : f.hdr.data()) REQUIRE(v < 50.0f);  // no sun-disc radiance anywhere
    // In the open sky the disc is there and very bright.
    s.sun.x_px = 150;
    s.sun.y_px = 60;
    const Frame g = render_at(p, s);
    CHECK(g.sun_visible > 0.5);
    CHECK(luminance(g.hdr.pixel(150, 60)) > 10.0f);
}

TEST_CASE("Hunt effect: s falls with the sun and stays above grey: the paper's s greys a set sun", "[render]") {
    const Photo& p = palm_island();
    RelightSettings s;
    s.sun.placement = SunPlacement::angles;
    double last = 1.0;
    for (double e : {40.0, 10.0, 2.0, -5.0}) {
        s.sun.elevation_deg = e;
        const Frame g = render_at(p, s);
        INFO("sun at " << e << " deg: s = " << g.hunt_s);
        CHECK(g.hunt_s <= last);
        CHECK(g.hunt_s > 0.1);  // the skylight keeps some colour
        last = g.hunt_s;
    }
    CHECK(last < 0.5);  // twilight greys most of it
    s.sun.placement = SunPlacement::original;
    CHECK(render_at(p, s).hunt_s == Approx(1.0));

    // The paper's s: visible sun power only; below the horizon the foreground is grey.
    s.sun.placement = SunPlacement::angles;
    s.foreground.hunt_light = "sun";
    s.sun.elevation_deg = -5.0;
    const Frame f = render_at(p, s);
    CHECK(f.hunt_s == 0.0);
    const ImageF& fg = f.aovs.at("foreground");
    for (int y = 0; y < fg.height(); y += 13)
        for (int x = 0; x < fg.width(); x += 13) {
            const float* c = fg.pixel(x, y);
            REQUIRE(c[0] == Approx(c[1]).margin(1e-5));
            REQUIRE(c[1] == Approx(c[2]).margin(1e-5));
        }
}

namespace {
// lab mean and deviation of `img` after applying `f` to every pixel.
void transferred_statistics(const LabTransfer& f, const ImageF& img, double mean[3], double stdev[3]) {
    ImageF out(img.width(), img.height(), 3);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) f.apply(img.pixel(x, y), out.pixel(x, y));
    lab_statistics(out, ImageF(img.width(), img.height(), 1, 1.0f), ExecContext(), mean, stdev);
}
}  // namespace

TEST_CASE("colour transfer reproduces the target lab means and deviations", "[render][transfer]") {
    ImageF img(64, 48, 3);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            Rng r(hash_key(5, StageId::test, x, y, 0, 0));
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = float(0.05 + 0.6 * r.uniform_double());
        }
    const ImageF ones(64, 48, 1, 1.0f);
    LabTransfer f;
    lab_statistics(img, ones, ExecContext(), f.src_mean, f.src_std);
    const double tm[3] = {-0.4, 0.05, -0.02}, ts[3] = {0.1, 0.03, 0.02};
    for (int i = 0; i < 3; ++i) {
        f.tgt_mean[i] = tm[i];
        f.tgt_std[i] = ts[i];
    }
    double m[3], sd[3];
    transferred_statistics(f, img, m, sd);
    for (int i = 0; i < 3; ++i) {
        CHECK(m[i] == Approx(tm[i]).margin(2e-3));
        CHECK(sd[i] == Approx(ts[i]).epsilon(0.02));
    }
}

TEST_CASE("shifted transfer: deviations scaled as f, the change of mean passed through", "[render][transfer]") {
    // Colours spread around a mean mu1; f was fitted on a render with mean mu0 and its own
    // spread. g = f.shifted(mu1) must give mean mu_tgt + (mu1 - mu0) and std sd1 sd_tgt / sd_src
    // (closed form), and be f itself when mu1 = mu0.
    ImageF img(64, 48, 3);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            Rng r(hash_key(6, StageId::test, x, y, 0, 0));
            img.at(x, y, 0) = float(0.30 + 0.2 * r.uniform_double());
            img.at(x, y, 1) = float(0.20 + 0.1 * r.uniform_double());
            img.at(x, y, 2) = float(0.08 + 0.05 * r.uniform_double());
        }
    const ImageF ones(64, 48, 1, 1.0f);
    double mu1[3], sd1[3];
    lab_statistics(img, ones, ExecContext(), mu1, sd1);
    LabTransfer f;
    const double m0[3] = {mu1[0] - 0.5, mu1[1] + 0.04, mu1[2] - 0.03}, s0[3] = {0.2, 0.05, 0.04};
    const double mt[3] = {-0.9, 0.02, -0.05}, st[3] = {0.05, 0.01, 0.02};
    for (int i = 0; i < 3; ++i) {
        f.src_mean[i] = m0[i];
        f.src_std[i] = s0[i];
        f.tgt_mean[i] = mt[i];
        f.tgt_std[i] = st[i];
    }
    const LabTransfer g = f.shifted(mu1);
    double m[3], sd[3];
    transferred_statistics(g, img, m, sd);
    for (int i = 0; i < 3; ++i) {
        CHECK(m[i] == Approx(mt[i] + (mu1[i] - m0[i])).margin(2e-3));
        CHECK(sd[i] == Approx(sd1[i] * st[i] / s0[i]).epsilon(0.03));
    }
    // The plain f scales the change of mean too: its output mean differs by (1 - k) times it.
    transferred_statistics(f, img, m, sd);
    CHECK(m[0] == Approx(mt[0] + (mu1[0] - m0[0]) * st[0] / s0[0]).margin(2e-3));
    // At the original mean, g is f.
    const LabTransfer same = f.shifted(m0);
    for (int i = 0; i < 3; ++i) {
        CHECK(same.src_mean[i] == f.src_mean[i]);
        CHECK(same.tgt_mean[i] == f.tgt_mean[i]);
    }
    RelightSettings bad;
    bad.transfer.shift = "both";
    CHECK(!validate(bad).is_ok());
    bad.transfer.shift = "scaled";
    CHECK(validate(bad).is_ok());
}

TEST_CASE("Laplacian blend: constants stay constant: a hard mask leaves no seam", "[render][blend]") {
    const ImageF a(200, 150, 3, 0.7f), b(200, 150, 3, 0.7f);
    ImageF mask(200, 150, 1, 0.0f);
    for (int y = 0; y < 150; ++y)
        for (int x = 0; x < 100; ++x) mask.at(x, y, 0) = 1.0f;
    const ImageF same = imaging::laplacian_blend(a, b, mask, ExecContext());
    for (float v : same.data()) REQUIRE(v == Approx(0.7f).margin(1e-5));
    // Two different constants: the result stays between them and changes smoothly across
    // the seam (largest step between neighbours under a quarter of the jump).
    const ImageF c(200, 150, 3, 0.2f);
    const ImageF mixed = imaging::laplacian_blend(a, c, mask, ExecContext());
    float max_step = 0.0f;
    for (int y = 0; y < 150; ++y)
        for (int x = 1; x < 200; ++x) {
            REQUIRE(mixed.at(x, y, 0) >= 0.2f - 1e-4f);
            REQUIRE(mixed.at(x, y, 0) <= 0.7f + 1e-4f);
            max_step = std::max(max_step, std::fabs(mixed.at(x, y, 0) - mixed.at(x - 1, y, 0)));
        }
    CHECK(max_step < 0.25f * 0.5f);
    CHECK(mixed.at(5, 75, 0) == Approx(0.7f).margin(0.01));
    CHECK(mixed.at(195, 75, 0) == Approx(0.2f).margin(0.01));
}

TEST_CASE("Laplacian blend of one band is the alpha blend: no halo around a thin post", "[render][blend]") {
    // A bright sky over a dark ground, a 3-pixel post of ground standing in the sky.
    const int w = 200, h = 100;
    const ImageF sky(w, h, 3, 0.9f), fg(w, h, 3, 0.1f);
    ImageF alpha(w, h, 1, 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 99; x <= 101; ++x) alpha.at(x, y, 0) = 0.0f;
    ImageF d(w, h, 3, 0.8f);  // sky - fg
    const std::vector<ImageF> gm = imaging::gaussian_pyramid(alpha, 4, ExecContext());
    // One band, the mask's pyramid longer: out = fg + alpha d exactly.
    const ImageF one = imaging::collapse_blend(imaging::gaussian_pyramid(d, 1, ExecContext()), gm, fg, ExecContext());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            REQUIRE(one.at(x, y, 1) == Approx(0.1f + alpha.at(x, y, 0) * 0.8f).margin(1e-6));
    // Four bands: the sky beside the post takes part of the ground's low frequencies (a
    // dark halo) and the post part of the sky's.
    const ImageF four = imaging::collapse_blend(imaging::gaussian_pyramid(d, 4, ExecContext()), gm, fg, ExecContext());
    CHECK(four.at(104, 50, 1) < 0.9f - 0.05f);
    CHECK(four.at(100, 50, 1) > 0.1f + 0.05f);
    CHECK(four.at(5, 50, 1) == Approx(0.9f).margin(1e-4));

    RelightSettings bad;
    bad.blend.levels = 0;
    CHECK(!validate(bad).is_ok());
    bad.blend.levels = 5;
    CHECK(!validate(bad).is_ok());
    bad.blend.levels = 4;
    CHECK(validate(bad).is_ok());
}

TEST_CASE("a low sun behind palm crowns: one blend band keeps the sky beside them, four darken it", "[render][blend]") {
    // The sky pixels (alpha >= 0.95) within 4 px of ground (alpha < 0.5): the crowns and the
    // island's skyline. The four-band blend mixes the dark ground into them.
    const Photo& p = palm_island();
    RelightSettings s = sun_at(6.0, 5.0);
    const Frame one = render_at(p, s);
    s.blend.levels = 4;
    const Frame four = render_at(p, s);
    const ImageF& a = p.scene.sky_alpha;
    const int w = a.width(), h = a.height();
    double sum1 = 0.0, sum4 = 0.0;
    int n = 0;
    for (int y = 4; y < h - 4; ++y)
        for (int x = 4; x < w - 4; ++x) {
            if (a.at(x, y, 0) < 0.95f) continue;
            bool near = false;
            for (int dy = -4; dy <= 4 && !near; ++dy)
                for (int dx = -4; dx <= 4 && !near; ++dx) near = a.at(x + dx, y + dy, 0) < 0.5f;
            if (!near) continue;
            const float* p1 = one.image.pixel(x, y);
            const float* p4 = four.image.pixel(x, y);
            sum1 += p1[0] + p1[1] + p1[2];
            sum4 += p4[0] + p4[1] + p4[2];
            ++n;
        }
    INFO(n << " sky pixels beside the ground; mean display sum " << sum1 / std::max(n, 1) << " (1 band) vs "
           << sum4 / std::max(n, 1) << " (4 bands)");
    REQUIRE(n > 100);
    CHECK(sum1 > 1.04 * sum4);  // measured 1.07 (364 pixels)
}

TEST_CASE("relight is bit-identical for 1 and 2 threads", "[render][determinism]") {
    const Photo& p = palm_island();
    RelightSettings s;
    s.sun.placement = SunPlacement::angles;
    s.sun.elevation_deg = 8.0;
    s.sun.azimuth_deg = -20.0;
    const Frame a = render_at(p, s, ExecContext(ExecSettings{1, 64, 0}));
    const Frame b = render_at(p, s, ExecContext(ExecSettings{2, 16, 0}));
    CHECK(a.image == b.image);
    CHECK(a.hdr == b.hdr);
}

TEST_CASE("golden: a small relit photo at noon, golden hour and sunset", "[render][golden]") {
    // The palm-island photo at 1/3 size (256 x 171), analysed, relit at 45, 10 and 1 degrees.
    const test::Photo small_photo = test::downsized_photo("cumulus_sea_palm_island_01.png", 3);
    const ImageF& small = small_photo.img.rgb;
    const analysis::Scene& sc = small_photo.scene;
    const atmosphere::Sky sky(test::default_luts());
    const auto dir = test::output_dir("relit_small");
    for (const auto& [el, name] : {std::pair{45.0, "noon.png"}, {10.0, "golden.png"}, {1.0, "sunset.png"}}) {
        INFO(name);
        RelightSettings s;
        s.sun.placement = SunPlacement::angles;
        s.sun.elevation_deg = el;
        s.sun.azimuth_deg = 5.0;
        Frame f;
        REQUIRE(relight(small, sc, sky, s, ExecContext(ExecSettings{2, 64, 0}), f, nullptr, &test::cloud_resources()).is_ok());
        io::WriteSettings ws;
        ws.dither = false;
        const auto out = dir / name;
        REQUIRE(io::write_image(out.string(), f.image, nullptr, ws).is_ok());
        const auto outcome = test::compare_with_golden("relit_small", name, out);
        INFO(outcome.report);
        CHECK(outcome.passed);
    }
}

TEST_CASE("sunshift render: bundle in, relit image out: bad placements refused", "[render][cli][bad]") {
    test::TempDir tmp;
    const std::string photo = test::photo("cumulus_sea_palm_island_01.png").string();
    auto r = test::run_cli("analyze '" + photo + "' -o '" + (tmp / "scene").string() + "' -q");
    REQUIRE(r.exit_code == 0);
    r = test::run_cli("render '" + (tmp / "scene").string() + "' --sun-elevation 10 --sun-azimuth 0 -o '" +
                      (tmp / "out.png").string() + "' --timings --aovs '" + (tmp / "aovs").string() + "'");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(std::filesystem::exists(tmp / "out.png"));
    CHECK(std::filesystem::exists(tmp / "aovs" / "sky.exr"));
    CHECK(r.out.find("Laplacian blend") != std::string::npos);
    // Straight from the photo, to an EXR (linear).
    r = test::run_cli("render '" + photo + "' --sun-delta -5,10 -o '" + (tmp / "out.exr").string() + "' -q");
    CHECK(r.exit_code == 0);
    // Two placements at once, a lone --sun-elevation, a bad --sun-to: usage errors.
    r = test::run_cli("render '" + photo + "' --sun-to 1,2 --sun-delta 1,1 -o '" + (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 1);
    r = test::run_cli("render '" + photo + "' --sun-elevation 5 -o '" + (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 1);
    r = test::run_cli("render '" + photo + "' --sun-to 1,two -o '" + (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 1);
    // Analysis options: taken with a photo input (the inline analysis honours them: a
    // horizon override reaches the output's camera), refused with a bundle (already analysed).
    r = test::run_cli("render '" + (tmp / "scene").string() + "' --vfov 60 --sun-elevation 5 --sun-azimuth 0 -o '" +
                      (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("photo input") != std::string::npos);
    r = test::run_cli("render '" + photo + "' --horizon-angle 5 -o '" + (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 1);  // --horizon-angle needs --horizon-height
    CHECK(!std::filesystem::exists(tmp / "x.png"));
    r = test::run_cli("render '" + photo + "' --horizon-angle 5 --horizon-height 300 --no-sky-extend --sun-elevation 5 "
                      "--sun-azimuth 0 -o '" + (tmp / "h.exr").string() + "' -q");
    CHECK(r.exit_code == 0);
    std::unique_ptr<OIIO::ImageInput> in(OIIO::ImageInput::open((tmp / "h.exr").string()).release());
    REQUIRE(in);
    const std::string camera = in->spec().get_string_attribute("sunshift:camera");
    INFO("camera metadata: " << camera);
    CHECK(camera.find("roll 5.0") != std::string::npos);

    // A sunless analysis: the original sun is guessed from the sky, or set by --original-sun
    // (recorded in the metadata); a bad one is a usage error.
    r = test::run_cli("analyze '" + photo + "' --no-sun -o '" + (tmp / "nosun").string() + "' -q");
    REQUIRE(r.exit_code == 0);
    const auto original_of = [&](const std::string& flags) {
        const auto out = tmp / "o.exr";
        const auto rr = test::run_cli("render '" + (tmp / "nosun").string() + "' --sun-elevation 5 --sun-azimuth 0 " +
                                      flags + " -o '" + out.string() + "' -q");
        REQUIRE(rr.exit_code == 0);
        std::unique_ptr<OIIO::ImageInput> f(OIIO::ImageInput::open(out.string()).release());
        REQUIRE(f);
        return f->spec().get_string_attribute("sunshift:original_sun");
    };
    const std::string guessed = original_of(""), given = original_of("--original-sun 30,90");
    INFO("guessed: " << guessed << "; given: " << given);
    CHECK(guessed.rfind("guessed elevation", 0) == 0);
    CHECK(given.rfind("default elevation 30.0", 0) == 0);
    CHECK(given.find("azimuth 90.0") != std::string::npos);
    r = test::run_cli("render '" + (tmp / "nosun").string() + "' --original-sun 100,0 -o '" + (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 1);
    CHECK(!std::filesystem::exists(tmp / "x.png"));
}

TEST_CASE("sun guess of a sunless sky: lower for a darker or redder sky, grey is no sunset", "[render]") {
    using C = std::array<double, 3>;
    const double day = guess_sun_elevation(C{0.25, 0.38, 0.60});
    const double dim = guess_sun_elevation(C{0.06, 0.09, 0.14});      // the same blue, 4x darker
    const double dark = guess_sun_elevation(C{0.02, 0.03, 0.045});
    const double golden = guess_sun_elevation(C{0.45, 0.36, 0.30});   // bright but red
    const double grey = guess_sun_elevation(C{0.40, 0.40, 0.40});     // overcast
    const double purple = guess_sun_elevation(C{0.35, 0.26, 0.52});   // blue hour
    CHECK(day == Approx(35.0));
    CHECK(dim < day);
    CHECK(dark < dim);
    CHECK(dark == Approx(-2.0));
    CHECK(golden <= 4.0);
    CHECK(grey == Approx(35.0));
    CHECK(purple == Approx(-2.0));
    // Monotonic in brightness for a fixed colour, always within [-2, 35].
    double last = -10.0;
    for (double k = 0.01; k < 2.0; k *= 1.3) {
        const double e = guess_sun_elevation(C{0.3 * k, 0.4 * k, 0.6 * k});
        CHECK(e >= last);
        CHECK((e >= -2.0 && e <= 35.0));
        last = e;
    }
}

TEST_CASE("cloud cover for the split keeps its value up to the skyline", "[render]") {
    // Sky above row 60 with a soft 8-row edge; clouds cover the sky uniformly (half, then
    // all), limited to the alpha as the analysis does.
    const int w = 160, h = 120;
    ImageF alpha(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) alpha.at(x, y, 0) = float(std::clamp((64.0 - y) / 8.0, 0.0, 1.0));
    for (const float c : {0.5f, 1.0f}) {
        ImageF cloud(w, h, 1);
        for (std::size_t i = 0; i < cloud.size(); ++i) cloud.data()[i] = c * alpha.data()[i];
        const ImageF cover = cloud_cover(cloud, alpha, ImageF(), 0.02 * h * 4, ExecContext());  // 1/4 size
        REQUIRE(cover.width() == w / 4);
        for (int y = 0; y < 15; ++y)  // cells of rows 0-59
            for (int x = 0; x < w / 4; x += 3) {
                INFO("cover " << c << " at cell row " << y);
                REQUIRE(cover.at(x, y, 0) == Approx(c).margin(0.03));
            }
        // A large sun in that overcast (its pixels cleared of cloud, as the analysis does)
        // reads as the cover around it, not as a clear hole.
        ImageF sun(w, h, 1, 0.0f);
        for (int y = 10; y < 40; ++y)
            for (int x = 60; x < 100; ++x) {
                sun.at(x, y, 0) = 1.0f;
                cloud.at(x, y, 0) = 0.0f;
            }
        const ImageF with_sun = cloud_cover(cloud, alpha, sun, 0.02 * h * 4, ExecContext());
        INFO("cover " << c << " at the sun's centre");
        CHECK(with_sun.at(20, 6, 0) == Approx(c).margin(0.05));
        CHECK(cloud_cover(cloud, alpha, ImageF(), 0.02 * h * 4, ExecContext()).at(20, 6, 0) < 0.5f * c);
    }
}

TEST_CASE("push-pull fill: known pixels kept, a hole in a constant filled with the constant", "[render]") {
    ImageF img(64, 48, 3, 0.4f), hole(64, 48, 1, 0.0f);
    for (int y = 10; y < 30; ++y)
        for (int x = 20; x < 44; ++x) {
            hole.at(x, y, 0) = 1.0f;
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = 9.0f;  // garbage under the hole
        }
    const ImageF f = imaging::push_pull_fill(img, hole, ExecContext());
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) REQUIRE(f.at(x, y, c) == Approx(0.4f).margin(1e-5));
    // A horizontal ramp: the fill stays within the ramp's range at the hole.
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = hole.at(x, y, 0) > 0 ? 9.0f : float(x) / 63.0f;
    const ImageF g = imaging::push_pull_fill(img, hole, ExecContext());
    for (int y = 10; y < 30; ++y)
        for (int x = 20; x < 44; ++x) {
            REQUIRE(g.at(x, y, 0) >= 0.0f);
            REQUIRE(g.at(x, y, 0) <= 1.0f);
        }
    CHECK(g.at(5, 5, 0) == Approx(5.0f / 63.0f));
}

namespace {

// The example photo (a clipped low sun with glare over a ridge) at 1/4 size, analysed.
const Photo& example_sun() {
    static const Photo p = [] {
        Photo q;
        io::LoadedImage full;
        REQUIRE(io::read_image(test::example_photo().string(), full).is_ok());
        q.img = full;
        q.img.rgb = imaging::downsample(full.rgb, 4, ExecContext());
        q.img.info.path.clear();
        REQUIRE(analysis::analyze(q.img.rgb, q.img.info, analysis::AnalysisSettings{}, ExecContext(), q.scene).is_ok());
        REQUIRE(q.scene.sun.present);
        return q;
    }();
    return p;
}

// Mean luminance of `img` over a disc.
double disc_mean(const ImageF& img, double cx, double cy, double r) {
    double s = 0, n = 0;
    for (int y = std::max(0, int(cy - r)); y < std::min(img.height(), int(cy + r) + 1); ++y)
        for (int x = std::max(0, int(cx - r)); x < std::min(img.width(), int(cx + r) + 1); ++x)
            if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) <= r) {
                s += luminance(img.pixel(x, y));
                n += 1;
            }
    return n > 0 ? s / n : 0.0;
}

}  // namespace

TEST_CASE("a moved sun takes its glare along: the old place darkens, the new one brightens", "[render][glare]") {
    const Photo& p = example_sun();
    const double r = std::max(4.0, p.scene.sun.radius_px);
    RelightSettings s;
    const Frame same = render_at(p, s);
    s.sun.placement = SunPlacement::pixel;
    s.sun.x_px = p.scene.sun.x;
    s.sun.y_px = std::max(5.0, p.scene.sun.y - 0.5 * p.img.rgb.height());  // half a frame higher
    const Frame moved = render_at(p, s);
    const double x0 = p.scene.sun.x, y0 = p.scene.sun.y;
    const double old_before = disc_mean(same.image, x0, y0, 0.5 * r);
    const double old_after = disc_mean(moved.image, x0, y0, 0.5 * r);
    const double new_before = disc_mean(same.image, s.sun.x_px, s.sun.y_px, 0.5 * r);
    const double new_after = disc_mean(moved.image, s.sun.x_px, s.sun.y_px, 0.5 * r);
    // The old place against the sky 4 radii to either side (the frame's exposure follows
    // the foreground, so absolute values move with it): a sun stands out, its absence not.
    const auto contrast = [&](const Frame& f) {
        const double side = 0.5 * (disc_mean(f.image, x0 - 4 * r, y0, 0.5 * r) + disc_mean(f.image, x0 + 4 * r, y0, 0.5 * r));
        return disc_mean(f.image, x0, y0, 0.5 * r) / std::max(side, 1e-6);
    };
    const double c_before = contrast(same), c_after = contrast(moved);
    INFO("old place " << old_before << " -> " << old_after << " (contrast to its sides " << c_before << " -> "
                      << c_after << "), new place " << new_before << " -> " << new_after);
    CHECK(old_before > 0.8);              // the photo's sun is clipped white
    CHECK(c_after < 0.8 * c_before);      // ... and gone from there (a faint halo stays)
    CHECK(c_after < 1.2);
    CHECK(new_after > 1.3 * new_before);  // the glow is at the new sun
    CHECK(new_after > old_after);
}

TEST_CASE("the photo's glare veil over the foreground: bounded, on the ground near the sun only", "[render][glare]") {
    // The example's low sun veils the ridge below it. The plan's veil is zero on full sky,
    // at most 70 % of a foreground pixel, positive on the ground just below the sun, and
    // falls off away from it.
    const Photo& p = example_sun();
    const atmosphere::Sky sky(test::default_luts());
    RelightPlan plan;
    REQUIRE(make_plan(p.img.rgb, p.scene, sky, RelightSettings{}, ExecContext(), plan, nullptr, &test::cloud_resources()).is_ok());
    const MapCrop& veil = plan.data().glare_foreground;
    REQUIRE(!veil.values.empty());
    const ImageF& alpha = p.scene.sky_alpha;
    double near = 0, near_n = 0, far = 0, far_n = 0;
    const double r = plan.data().glare_radius_px;
    for (int j = 0; j < veil.values.height(); ++j)
        for (int i = 0; i < veil.values.width(); ++i) {
            const int x = veil.x0 + i, y = veil.y0 + j;
            const float* v = veil.values.pixel(i, j);
            const float a = alpha.at(x, y, 0);
            // The bound eases to 0 over the halo's taper (6 to 8 sun radii, 0.75 R to R):
            // no edge at R.
            const double d = std::hypot(x + 0.5 - p.scene.sun.x, y + 0.5 - p.scene.sun.y);
            const double u = std::clamp((r - d) / (0.25 * r), 0.0, 1.0);
            const float taper = float(u * u * (3.0 - 2.0 * u));
            for (int c = 0; c < 3; ++c) {
                REQUIRE(v[c] >= 0.0f);
                REQUIRE(v[c] <= 0.7f * taper * std::max(0.0f, p.img.rgb.at(x, y, c)) * (1.0f - a) + 1e-5f);
            }
            if (a > 0.01f) continue;
            const double l = luminance(v);
            if (d < 0.25 * r) { near += l; near_n += 1; }
            if (d > 0.75 * r) { far += l; far_n += 1; }
        }
    REQUIRE(near_n > 0);
    REQUIRE(far_n > 0);
    INFO("mean veil near the sun " << near / near_n << ", far " << far / far_n);
    CHECK(near / near_n > 0.01);
    CHECK(near / near_n > 3.0 * far / far_n);
    // The same sun found by an HDR photo's radiance: what rings it is the sky's aureole, not
    // the camera's veil, and the ground keeps all of its light.
    analysis::Scene hdr = p.scene;
    hdr.sun.radiance_ratio = 500.0;
    RelightPlan hdr_plan;
    REQUIRE(make_plan(p.img.rgb, hdr, sky, RelightSettings{}, ExecContext(), hdr_plan, nullptr, &test::cloud_resources()).is_ok());
    for (float v : hdr_plan.data().glare_foreground.values.data()) REQUIRE(v == 0.0f);
}

TEST_CASE("the photo's flare ghost leaves the ground once the sun moves, and only then", "[render][glare][ghosts]") {
    // The example's green ghost on the meadow (analysis/flare_ghosts.cpp): the plan's layer is
    // bounded by 80 % of the photo on the ground and zero on the sky; at the photo's own sun
    // nothing changes; with the sun at 30 degrees the disc's colour excess over the ground
    // around it falls to less than half of what it is with the ghost left in the scene.
    const Photo& p = example_sun();
    REQUIRE(p.scene.ghosts.size() == 1);
    const analysis::FlareGhost& g = p.scene.ghosts[0];
    Photo kept = p;
    kept.scene.ghosts.clear();
    const atmosphere::Sky sky(test::default_luts());
    RelightPlan plan;
    REQUIRE(make_plan(p.img.rgb, p.scene, sky, RelightSettings{}, ExecContext(), plan, nullptr, &test::cloud_resources()).is_ok());
    const MapCrop& layer = plan.data().flare_ghosts;
    REQUIRE(!layer.values.empty());
    double peak = 0;
    for (int j = 0; j < layer.values.height(); ++j)
        for (int i = 0; i < layer.values.width(); ++i) {
            const int x = layer.x0 + i, y = layer.y0 + j;
            const float a = p.scene.sky_alpha.at(x, y, 0);
            for (int c = 0; c < 3; ++c) {
                const float v = layer.values.pixel(i, j)[c];
                REQUIRE(v >= 0.0f);
                REQUIRE(v <= 0.8f * std::max(0.0f, p.img.rgb.at(x, y, c)) * (1.0f - a) + 1e-6f);
                peak = std::max(peak, double(v));
            }
        }
    CHECK(peak > 0.05);
    // At the photo's sun: the same frame with or without the ghost in the scene.
    CHECK(render_at(p, RelightSettings{}).image == render_at(kept, RelightSettings{}).image);
    // Moved: the disc's mean colour against the ring 2-2.6 r around it.
    const RelightSettings noon = test::sun_at(30.0, 15.0, "keep");
    const auto excess = [&](const Frame& f) {
        double in[3] = {0, 0, 0}, out[3] = {0, 0, 0}, n_in = 0, n_out = 0;
        for (int y = int(g.y - 3 * g.radius_px); y <= int(g.y + 3 * g.radius_px); ++y)
            for (int x = int(g.x - 3 * g.radius_px); x <= int(g.x + 3 * g.radius_px); ++x) {
                const double d = std::hypot(x + 0.5 - g.x, y + 0.5 - g.y) / g.radius_px;
                const float* px = f.image.pixel(x, y);
                if (d < 0.9) {
                    for (int c = 0; c < 3; ++c) in[c] += px[c];
                    n_in += 1;
                } else if (d >= 2.0 && d < 2.6) {
                    for (int c = 0; c < 3; ++c) out[c] += px[c];
                    n_out += 1;
                }
            }
        double e = 0;
        for (int c = 0; c < 3; ++c) e += std::pow(in[c] / n_in - out[c] / n_out, 2);
        return std::sqrt(e);
    };
    const double with_ghost = excess(render_at(kept, noon)), removed = excess(render_at(p, noon));
    INFO("ghost disc's excess over the ground at 30 deg: " << with_ghost << " kept, " << removed << " removed");
    CHECK(with_ghost > 0.1);
    CHECK(removed < 0.5 * with_ghost);
}

TEST_CASE("a clear sky's sun leaves no white 'cloud' where it was", "[render][glare]") {
    // HYTA calls the white glare beside midday clear's sun cloud (a crescent hugging the
    // clipped fill). Once the sun has set to 10 degrees that "cloud" must go with the halo:
    // the sky there no brighter than the clear sky at the same distance from the old sun.
    const Photo p = downsized_photo("sun_visible_midday_clear_01.jpg", 2);
    REQUIRE(p.scene.sun.present);
    const Frame f = render_with_sun_at(p, 10.0, 5.0);
    const double x0 = p.scene.sun.x, y0 = p.scene.sun.y, rf = p.scene.sun.radius_px;
    // Row by row (the sky's gradient runs with the elevation): the mean luminance of the
    // "cloud" (mask >= 0.5) and of the clear sky (mask <= 0.1) between 1 and 2 fill radii.
    double ratio_sum = 0.0, rows = 0.0, cloud_px = 0.0;
    for (int y = 0; y < f.image.height(); ++y) {
        double lum[2] = {0, 0}, n[2] = {0, 0};
        for (int x = 0; x < f.image.width(); ++x) {
            const double d = std::hypot(x + 0.5 - x0, y + 0.5 - y0);
            if (d < rf || d > 2.0 * rf || p.scene.sky_alpha.at(x, y, 0) < 0.99f) continue;
            const float c = p.scene.cloud_mask.at(x, y, 0);
            if (c > 0.1f && c < 0.5f) continue;
            const int k = c >= 0.5f ? 1 : 0;
            lum[k] += luminance(f.image.pixel(x, y));
            n[k] += 1;
        }
        if (n[0] < 10 || n[1] < 10) continue;
        ratio_sum += (lum[1] / n[1]) / (lum[0] / n[0]);
        rows += 1;
        cloud_px += n[1];
    }
    REQUIRE(rows >= 20);  // rows crossing the crescent and clear sky
    const double ratio = ratio_sum / rows;
    INFO("'cloud' / clear sky at 1-2 fill radii: " << ratio << " (" << rows << " rows, " << cloud_px << " cloud px)");
    CHECK(ratio < 1.05);
}

TEST_CASE("a sun in bright cloud leaves cloud, not a disc of clear sky or a hole, when it moves", "[render][glare]") {
    // The sun of the bright-clouds lake photo glares through white cloud: its fill is large
    // (0.11 of the height at full size), and the analysis clears the cloud mask over it. Moved
    // to 45, 10 and 1 degrees, the sky where the fill was must look like the cloud around it,
    // not like a disc of the fitted background, of clear sky, or a hole (the volume's forward
    // peak toward the old sun, 40-50 times the photo's clipped white, took the ratio to 0.01).
    const Photo p = downsized_photo("sun_glare_bright_clouds_mountain_lake_01.jpg", 1);
    REQUIRE(p.scene.sun.present);
    // Kept clouds at three heights, and the paper's clouds (rendered inside the cloud mask,
    // which the analysis clears over the sun: a disc of clear sky before they took the
    // disc of a sun in cloud too).
    for (const auto& [el, mode] : {std::pair{45.0, "keep"}, {10.0, "keep"}, {1.0, "keep"}, {10.0, "paper"}}) {
        const Frame f = render_at(p, test::sun_at(el, 5.0, mode));
        const double x0 = p.scene.sun.x, y0 = p.scene.sun.y, rf = p.scene.sun.radius_px;
        double in = 0, n_in = 0, ring = 0, n_ring = 0;
        for (int y = 0; y < f.image.height(); ++y)
            for (int x = 0; x < f.image.width(); ++x) {
                if (p.scene.sky_alpha.at(x, y, 0) < 0.99f) continue;
                const double d = std::hypot(x + 0.5 - x0, y + 0.5 - y0);
                const double l = luminance(f.image.pixel(x, y));
                if (p.scene.sun_mask.at(x, y, 0) > 0.5f) {
                    in += l;
                    n_in += 1;
                } else if (d > 1.2 * rf && d < 1.6 * rf) {
                    ring += l;
                    n_ring += 1;
                }
            }
        REQUIRE(n_in > 1000);
        REQUIRE(n_ring > 1000);
        const double ratio = (in / n_in) / (ring / n_ring);
        // Measured: 1.01 at 45, 10 and 1 degrees kept, 0.96 paper (0.77 with its clear disc).
        // Before: 0.77 at 45 (the fill keeps 3/4 of
        // its excess, as the cloud around it does; 0.60 when the sun mask's cleared cloud let
        // the glare layer take all of it out) and about 0.1 at 10 and 1 (the volume's
        // forward peak toward the old sun, unrecorded by the clipped photo, in the ratio).
        INFO(mode << ", sun at " << el << " deg: where the sun was / the ring 1.2-1.6 fill radii around: " << ratio);
        CHECK(ratio > 0.8);
        CHECK(ratio < 1.25);
    }
}

TEST_CASE("a scene saved as a bundle and loaded back relights as the analysed one", "[render][bundle]") {
    // `sunshift render BUNDLE` is the main job's path: whatever the frame needs must survive
    // the bundle (its soft maps are 16-bit PNGs, so equal within their quantisation). Moves
    // of 15 and 30 degrees (transfer t 0.30 and 0.76) mix the transferred render in.
    const Photo& p = palm_island();
    test::TempDir tmp;
    REQUIRE(analysis::save_scene((tmp / "scene").string(), p.scene, p.img.rgb).is_ok());
    Photo loaded;
    loaded.img = p.img;
    REQUIRE(analysis::load_scene((tmp / "scene").string(), loaded.scene).is_ok());
    for (double drop : {15.0, 30.0}) {
        RelightSettings s;
        s.sun.placement = SunPlacement::delta;
        s.sun.elevation_deg = -drop;
        const Frame a = render_at(p, s), b = render_at(loaded, s);
        INFO("sun lowered by " << drop << " deg, t " << a.transfer_t);
        CHECK(a.transfer_t > 0.25);
        CHECK(a.transfer_t < 0.8);
        const ImageF all(a.image.width(), a.image.height(), 1, 1.0f);
        CHECK(psnr(a.image, b.image, all, true) >= 50.0);
    }
}

TEST_CASE("frames rendered into one Frame from one plan equal fresh ones", "[render][plan]") {
    const Photo& p = palm_island();
    const atmosphere::Sky sky(test::default_luts());
    RelightSettings s;
    s.sun.placement = SunPlacement::angles;
    RelightPlan plan;
    REQUIRE(make_plan(p.img.rgb, p.scene, sky, s, ExecContext(), plan, nullptr, &test::cloud_resources()).is_ok());
    Frame reused;
    for (double el : {30.0, 5.0, -2.0}) {
        s.sun.elevation_deg = el;
        s.sun.azimuth_deg = 10.0;
        REQUIRE(relight(plan, s, ExecContext(), reused).is_ok());
        Frame fresh;
        REQUIRE(relight(p.img.rgb, p.scene, sky, s, ExecContext(), fresh).is_ok());
        CHECK(reused.image == fresh.image);
        CHECK(reused.hdr == fresh.hdr);
    }
    // Settings the plan was made for are checked.
    s.sky.altitude_m = 500.0;
    Frame f;
    CHECK(relight(plan, s, ExecContext(), f).code() == StatusCode::invalid_argument);
}

TEST_CASE("Reinhard local tone map: the global operator on flat images, local contrast kept on edges",
          "[render][tonemap]") {
    // A flat image: every scale is uniform, V1 = L, so local = global.
    ImageF flat(64, 48, 3);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) flat.at(x, y, c) = 2.0f + 0.5f * c;
    ImageF a = flat, b = flat;
    post::tonemap_reinhard(a, 1.0, 4.0, ExecContext());
    post::tonemap_reinhard_local(b, 1.0, 4.0, ExecContext());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK(b.data()[i] == Approx(a.data()[i]).epsilon(1e-5));
    // A dark square in a bright field.
    ImageF edge(128, 128, 3, 8.0f);
    for (int y = 48; y < 80; ++y)
        for (int x = 48; x < 80; ++x)
            for (int c = 0; c < 3; ++c) edge.at(x, y, c) = 0.05f;
    ImageF g = edge, l = edge;
    post::tonemap_reinhard(g, 1.0, 8.0, ExecContext());
    post::tonemap_reinhard_local(l, 1.0, 8.0, ExecContext());
    for (const ImageF* img : {&g, &l})
        for (float v : img->data()) REQUIRE((v >= 0.0f && v <= 1.0f));
    // Far from edges (centre of the square, corner of the field) local = global.
    CHECK(l.at(64, 64, 0) == Approx(g.at(64, 64, 0)).epsilon(1e-3));
    CHECK(l.at(5, 5, 0) == Approx(g.at(5, 5, 0)).epsilon(1e-3));
    // Just inside the dark square's edge the surround at the chosen scale is dark: the
    // adaptation stays local, so the value is no darker than the global one and the bright
    // side just outside is no brighter (contrast across the edge is kept, not haloed).
    CHECK(l.at(49, 64, 0) >= g.at(49, 64, 0) * 0.999f);
    CHECK(l.at(46, 64, 0) <= g.at(46, 64, 0) * 1.001f);
}

TEST_CASE("aerial perspective: identity at the original sun, changes grow with depth", "[render][aerial]") {
    const Photo& p = example_sun();
    RelightSettings s;
    s.aerial.enabled = true;
    const Frame same = render_at(p, s);
    // At the original sun the haze taken out is put back unchanged.
    CHECK(psnr(same.image, p.img.rgb, p.scene.sky_alpha, false) >= 35.0);
    s.sun.placement = SunPlacement::angles;
    s.sun.elevation_deg = 30.0;
    s.sun.azimuth_deg = 40.0;
    const Frame with = render_at(p, s);
    s.aerial.enabled = false;
    const Frame without = render_at(p, s);
    // Mean |with - without| over foreground pixels, near (< 3 % of the scene's far depth)
    // and far (> 10 %).
    double near_d = 0, near_n = 0, far_d = 0, far_n = 0;
    for (int y = 0; y < p.img.rgb.height(); ++y)
        for (int x = 0; x < p.img.rgb.width(); ++x) {
            if (p.scene.sky_alpha.at(x, y, 0) > 0.5f) continue;
            const float d = p.scene.depth.at(x, y, 0);
            double diff = 0;
            for (int c = 0; c < 3; ++c) diff += std::fabs(with.hdr.at(x, y, c) - without.hdr.at(x, y, c));
            const double far_m = p.scene.depth_info.far_m;
            if (d < 0.03 * far_m) {
                near_d += diff;
                near_n += 1;
            } else if (d > 0.1 * far_m) {
                far_d += diff;
                far_n += 1;
            }
        }
    INFO("near " << near_n << " px, far " << far_n << " px");
    REQUIRE(near_n > 100);
    REQUIRE(far_n > 100);
    CHECK(far_d / far_n > 3.0 * (near_d / near_n));
}
