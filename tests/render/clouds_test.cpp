// The clouds pass (src/render/passes/clouds.cpp) on a real photo: keep gives the photo back
// at its own sun, remove leaves clear sky, a painted cloud over the sun dims the disc and
// the foreground, the frame does not depend on threads or tiles, bad masks are refused, and
// small goldens of each mode.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include <sunshift/analysis/analyze.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/color.h>
#include <sunshift/io/image_io.h>

#include "atmosphere/atmosphere_fixture.h"
#include "imaging/filters.h"
#include "render/render_fixture.h"
#include "support/image_compare.h"
#include "support/test_env.h"

#include <OpenImageIO/imageio.h>
#include <filesystem>
#include <memory>

using namespace sunshift;
using namespace sunshift::render;

namespace {

using test::sun_at;

double lum(const float* c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

using test::same_bits;

}  // namespace

TEST_CASE("clouds keep: at the photo's own sun the cloudy sky is the photo's", "[render][clouds]") {
    // The volume's ratio is exactly 1 for an unmoved sun (both lights from one sun, the same
    // renders behind the cloud): the photo's cloud pixels come back, PSNR >= 35 dB.
    const test::Photo& p = test::palm_island();
    RelightSettings s;
    s.clouds.mode = "keep";
    const Frame f = test::render_at(p, s);
    REQUIRE(f.cloud_rays > 0);
    ImageF cloudy(p.scene.width, p.scene.height, 1, 0.0f);
    int n = 0;
    for (int y = 0; y < p.scene.height; ++y)
        for (int x = 0; x < p.scene.width; ++x)
            if (p.scene.cloud_mask.at(x, y, 0) > 0.5f && p.scene.sky_alpha.at(x, y, 0) > 0.9f) {
                cloudy.at(x, y, 0) = 1.0f;
                ++n;
            }
    REQUIRE(n > 10000);
    const double db = test::psnr(f.image, p.img.rgb, cloudy, true);
    INFO("PSNR over the cloud pixels " << db << " dB");
    CHECK(db >= 35.0);
    // The cloud depth layer (for shadows and shafts): the photo's opacity (1 - mask) and a
    // distance inside the cloud shell's reach from the camera, on every cloud pixel.
    const ImageF& depth = f.aovs.at("cloud_depth");
    // (Marched one ray per 2 x 2 pixels: a pixel takes its nodes' opacity, so the mean.)
    int inside = 0;
    double err = 0;
    for (int y = 0; y < p.scene.height; ++y)
        for (int x = 0; x < p.scene.width; ++x) {
            if (cloudy.at(x, y, 0) == 0.0f) continue;
            err += std::fabs(depth.at(x, y, 0) - (1.0f - p.scene.cloud_mask.at(x, y, 0)));
            inside += depth.at(x, y, 1) > 1400.0f && depth.at(x, y, 1) < 150000.0f;
        }
    INFO("mean |T - (1 - mask)| " << err / n << "; distances in the shell's reach " << inside << " of " << n);
    CHECK(err / n < 0.05);
    CHECK(inside > 0.95 * n);
}

TEST_CASE("clouds remove: the photo's clouds become clear sky", "[render][clouds]") {
    // At the photo's own sun, band by band of 32 rows (the sky's colour changes with the
    // elevation), the removed clouds' blue / red is close to the clear sky's beside them,
    // where the kept clouds' near-white is far from it.
    const test::Photo& p = test::palm_island();
    RelightSettings s;
    s.clouds.mode = "keep";
    const Frame keep = test::render_at(p, s);
    s.clouds.mode = "remove";
    const Frame removed = test::render_at(p, s);
    CHECK(removed.cloud_rays == 0);
    auto distance = [&](const Frame& f) {
        double sum = 0;
        int bands = 0;
        for (int y0 = 0; y0 + 32 <= p.scene.height; y0 += 32) {
            double br[2][2] = {{0, 0}, {0, 0}}, n[2] = {0, 0};
            for (int y = y0; y < y0 + 32; ++y)
                for (int x = 0; x < p.scene.width; ++x) {
                    const float m = p.scene.cloud_mask.at(x, y, 0);
                    if (p.scene.sky_alpha.at(x, y, 0) < 0.95f || (m > 0.02f && m < 0.95f)) continue;
                    const int k = m >= 0.95f;
                    br[k][0] += f.hdr.at(x, y, 2);
                    br[k][1] += f.hdr.at(x, y, 0);
                    n[k] += 1;
                }
            if (n[0] < 200 || n[1] < 200) continue;
            sum += std::fabs(br[1][0] / br[1][1] - br[0][0] / br[0][1]);
            ++bands;
        }
        REQUIRE(bands >= 2);
        return sum / bands;
    };
    const double d_removed = distance(removed), d_keep = distance(keep);
    INFO("mean |blue/red of cloud pixels - of clear sky| per band: removed " << d_removed << ", kept " << d_keep);
    // Measured: removed 0.24, kept 0.83 (the clear sky near the horizon is hazier than the
    // fill pushed down from above it; the clear-sky weight taking half-cloud pixels made 0.52).
    CHECK(d_removed < 0.35 * d_keep);
    CHECK(d_removed < 0.3);
}

TEST_CASE("a painted cloud over the new sun dims its disc and the foreground's light", "[render][clouds]") {
    const test::Photo& p = test::palm_island();
    const int w = p.scene.width, h = p.scene.height;
    RelightSettings s = sun_at(25.0, 10.0, "add");
    // Where the new sun lands: found from a first frame's sun layer.
    const Frame clear_frame = test::render_at(p, s);
    double sx = 0, sy = 0, sw = 0;
    const ImageF& disc = clear_frame.aovs.at("sun");
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = lum(disc.pixel(x, y));
            sx += v * x;
            sy += v * y;
            sw += v;
        }
    REQUIRE(sw > 0);
    sx /= sw;
    sy /= sw;
    CloudResources painted = test::cloud_resources();
    painted.mask = ImageF(w, h, 1, 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (std::hypot(x - sx, y - sy) < 60) painted.mask.at(x, y, 0) = 1.0f;
    CloudResources unpainted = test::cloud_resources();
    unpainted.mask = ImageF(w, h, 1, 0.0f);
    const Frame open = test::render_at(p, s, ExecContext(), &unpainted);
    const Frame covered = test::render_at(p, s, ExecContext(), &painted);
    CHECK(open.sun_transmittance == 1.0);
    INFO("sun transmittance " << covered.sun_transmittance << ", visible " << covered.sun_visible << " (open "
                              << open.sun_visible << ")");
    CHECK(covered.sun_transmittance < 0.05);
    CHECK(covered.sun_visible < 0.05 * open.sun_visible);
    double disc_open = 0, disc_covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            disc_open += lum(open.aovs.at("sun").pixel(x, y));
            disc_covered += lum(covered.aovs.at("sun").pixel(x, y));
        }
    CHECK(disc_covered < 0.05 * disc_open);
    // The foreground loses the sun's share of its light.
    double fg_open = 0, fg_covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (p.scene.sky_alpha.at(x, y, 0) < 0.05f) {
                fg_open += lum(open.hdr.pixel(x, y));
                fg_covered += lum(covered.hdr.pixel(x, y));
            }
    CHECK(fg_covered < 0.9 * fg_open);
}

TEST_CASE("clouds: the same bits for any thread count and tile size", "[render][clouds][determinism]") {
    const test::Photo p = test::downsized_photo("cumulus_sea_palm_island_01.png", 3);
    for (const char* mode : {"keep", "procedural"}) {
        INFO(mode);
        const RelightSettings s = sun_at(8.0, -10.0, mode);
        const Frame a = test::render_at(p, s, ExecContext(ExecSettings{1, 64, 3}));
        const Frame b = test::render_at(p, s, ExecContext(ExecSettings{2, 16, 3}));
        REQUIRE(a.cloud_rays > 0);
        CHECK(a.cloud_rays == b.cloud_rays);
        CHECK(same_bits(a.hdr, b.hdr));
        // Another seed moves the jitter (rendered clouds only: keep's ratio barely).
        if (std::string(mode) == "procedural") {
            const Frame c = test::render_at(p, s, ExecContext(ExecSettings{2, 16, 4}));
            CHECK(!same_bits(c.hdr, a.hdr));
        }
    }
}

TEST_CASE("clouds add: a painted mask of the wrong size or depth is refused", "[render][clouds][bad-input]") {
    const test::Photo& p = test::palm_island();
    const atmosphere::Sky sky(test::default_luts());
    RelightSettings s = sun_at(20.0, 0.0, "add");
    CloudResources r = test::cloud_resources();
    r.mask = ImageF(100, 100, 1, 1.0f);
    RelightPlan plan;
    CHECK(make_plan(p.img.rgb, p.scene, sky, s, ExecContext(), plan, nullptr, &r).code() == StatusCode::bad_input);
    r.mask = ImageF(p.scene.width, p.scene.height, 3, 1.0f);
    CHECK(make_plan(p.img.rgb, p.scene, sky, s, ExecContext(), plan, nullptr, &r).code() == StatusCode::bad_input);
    s.clouds.mode = "fluffy";
    CHECK(make_plan(p.img.rgb, p.scene, sky, s, ExecContext(), plan, nullptr, &r).code() == StatusCode::invalid_argument);
    // A plan made for one mode refuses frames of another.
    s.clouds.mode = "keep";
    REQUIRE(make_plan(p.img.rgb, p.scene, sky, s, ExecContext(), plan, nullptr, &test::cloud_resources()).is_ok());
    s.clouds.mode = "remove";
    Frame f;
    CHECK(relight(plan, s, ExecContext(), f).code() == StatusCode::invalid_argument);
}

TEST_CASE("golden: the clouds of a small photo removed, added, procedural and as the paper renders them", "[render][golden][clouds]") {
    // The palm-island photo at 1/3 size (256 x 171), the sun at 6 degrees: keep is the
    // relit_small golden; here the other modes (add with the procedural coverage 0.4).
    const test::Photo small_photo = test::downsized_photo("cumulus_sea_palm_island_01.png", 3);
    const ImageF& small = small_photo.img.rgb;
    const analysis::Scene& sc = small_photo.scene;
    const atmosphere::Sky sky(test::default_luts());
    const auto dir = test::output_dir("relit_clouds");
    for (const char* mode : {"remove", "add", "procedural", "paper"}) {
        INFO(mode);
        RelightSettings s = sun_at(6.0, -20.0, mode);
        s.clouds.coverage = 0.4;
        Frame f;
        REQUIRE(relight(small, sc, sky, s, ExecContext(ExecSettings{2, 64, 0}), f, nullptr, &test::cloud_resources()).is_ok());
        io::WriteSettings ws;
        ws.dither = false;
        const std::string name = std::string(mode) + ".png";
        const auto out = dir / name;
        REQUIRE(io::write_image(out.string(), f.image, nullptr, ws).is_ok());
        const auto outcome = test::compare_with_golden("relit_clouds", name, out);
        INFO(outcome.report);
        CHECK(outcome.passed);
    }
}

TEST_CASE("sunshift render --clouds: modes, a painted mask, and bad cloud flags refused", "[render][clouds][cli][bad]") {
    test::TempDir tmp;
    const std::string photo = test::photo("cumulus_sea_palm_island_01.png").string();
    auto r = test::run_cli("analyze '" + photo + "' -o '" + (tmp / "scene").string() + "' -q");
    REQUIRE(r.exit_code == 0);
    const std::string scene = " '" + (tmp / "scene").string() + "'";
    // A painted mask: the top half of the frame cloud.
    ImageF mask(768, 512, 3, 0.0f);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 768; ++x)
            for (int c = 0; c < 3; ++c) mask.at(x, y, c) = 1.0f;
    REQUIRE(io::write_image((tmp / "mask.png").string(), mask, nullptr, io::WriteSettings{}).is_ok());
    r = test::run_cli("render" + scene + " --sun-elevation 10 --sun-azimuth 0 --clouds add --cloud-mask '" +
                      (tmp / "mask.png").string() + "' --scale 4 --timings -o '" + (tmp / "add.exr").string() + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("Clouds: march") != std::string::npos);
    CHECK(r.out.find("view rays marched") != std::string::npos);
    std::unique_ptr<OIIO::ImageInput> in(OIIO::ImageInput::open((tmp / "add.exr").string()).release());
    REQUIRE(in);
    CHECK(in->spec().get_string_attribute("sunshift:clouds") == "add");
    // Usage errors (exit 1): an unknown mode, a mask without add, a bad wind, steps out of range.
    for (const std::string& flags : std::vector<std::string>{"--clouds fluffy", "--cloud-mask '" + (tmp / "mask.png").string() + "'",
                                    "--clouds add --wind 3", "--cloud-steps 2", "--cloud-top 100"}) {
        INFO(flags);
        r = test::run_cli("render" + scene + " " + flags + " -o '" + (tmp / "x.png").string() + "'");
        CHECK(r.exit_code == 1);
    }
    // Bad input (exit 2): a missing mask, a mask of another size; no output written.
    r = test::run_cli("render" + scene + " --clouds add --cloud-mask '" + (tmp / "none.png").string() + "' -o '" +
                      (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 2);
    REQUIRE(io::write_image((tmp / "small.png").string(), ImageF(100, 50, 3, 1.0f), nullptr, io::WriteSettings{}).is_ok());
    r = test::run_cli("render" + scene + " --clouds add --cloud-mask '" + (tmp / "small.png").string() + "' -o '" +
                      (tmp / "x.png").string() + "'");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("cloud mask") != std::string::npos);
    CHECK(!std::filesystem::exists(tmp / "x.png"));
}

TEST_CASE("the cloud_ratio layer is zero outside the pixels the clouds pass wrote", "[render][clouds]") {
    const test::Photo& p = test::palm_island();
    render::RelightSettings s = test::sun_at(12.0, -10.0, "keep");
    s.quality.scale = 4;
    // Two frames into one Frame: the second's buffer holds the first's values where it does not
    // write; the layer must not show them.
    const atmosphere::Sky sky(test::default_luts());
    s.keep_aovs = true;
    render::Frame f;
    REQUIRE(render::relight(p.img.rgb, p.scene, sky, s, ExecContext(), f, nullptr, &test::cloud_resources()).is_ok());
    s.sun.elevation_deg = 3.0;
    REQUIRE(render::relight(p.img.rgb, p.scene, sky, s, ExecContext(), f, nullptr, &test::cloud_resources()).is_ok());
    const ImageF& ratio = f.aovs.at("cloud_ratio");
    const ImageF& alpha = f.aovs.at("sky_alpha");
    int ground_nonzero = 0;
    float largest = 0;
    for (int y = 0; y < ratio.height(); ++y)
        for (int x = 0; x < ratio.width(); ++x) {
            largest = std::max(largest, ratio.at(x, y, 0));
            if (alpha.at(x, y, 0) == 0.0f && ratio.at(x, y, 0) != 0.0f) ++ground_nonzero;
        }
    CHECK(ground_nonzero == 0);
    CHECK(largest < 50.0f);  // a ratio of radiances, not stale memory
}
