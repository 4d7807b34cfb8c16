// The frame as a list of passes (src/render/relight.cpp): the list's own consistency, the
// layers and timings that come from it, the quality scale that reaches every pass, and the
// switches of single passes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include <sunshift/atmosphere/sky.h>
#include <sunshift/render/relight.h>

#include "atmosphere/atmosphere_fixture.h"
#include "imaging/filters.h"
#include "render/plan/plan.h"
#include "render/render_fixture.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::render;

namespace {
using test::sun_at;
}  // namespace

TEST_CASE("the pass list: unique names, each layer published by the pass that names it, timings per pass",
          "[render][passes]") {
    const std::vector<PassDescription> list = frame_passes();
    REQUIRE(list.size() >= 12);
    std::set<std::string> names, layers;
    for (const PassDescription& d : list) {
        INFO(d.name);
        CHECK(!d.paper.empty());
        CHECK(!d.outputs.empty());
        CHECK(names.insert(d.name).second);
        for (const std::string& l : d.layers) layers.insert(l);
    }
    // The sky comes before the blend, the blend before the tone map, as the paper's figure 2.
    const auto at = [&](const std::string& n) {
        return std::find_if(list.begin(), list.end(), [&](const PassDescription& d) { return d.name == n; }) - list.begin();
    };
    CHECK(at("Sky (new sun)") < at("Laplacian blend"));
    CHECK(at("Laplacian blend") < at("Tone map"));

    // keep_aovs: exactly the layers the passes say they publish.
    const atmosphere::Sky sky(test::default_luts());
    RelightSettings s = sun_at(10.0, 5.0);
    s.keep_aovs = true;
    s.lighting.shadows = s.lighting.shafts = s.lighting.flare = true;  // every pass publishes
    Frame f;
    StageTimings t;
    REQUIRE(relight(test::palm_island().img.rgb, test::palm_island().scene, sky, s, ExecContext(), f, &t).is_ok());
    std::set<std::string> published;
    for (const auto& [name, img] : f.aovs) {
        published.insert(name);
        CHECK(img.width() == f.image.width());
        CHECK(img.height() == f.image.height());
    }
    CHECK(published == layers);
    // --timings: one row a pass under its name (plus the plan's rows and the parts).
    std::set<std::string> rows;
    for (const auto& [stage, ms] : t.entries()) {
        rows.insert(stage);
        CHECK(ms >= 0.0);
    }
    for (const std::string& n : names) CHECK(rows.count(n) == 1);
    CHECK(rows.count("Laplacian blend: sky + foreground rows") == 1);
}

TEST_CASE("half and quarter scale: the frame at that size, close to the full frame downsampled", "[render][passes][quality]") {
    const test::Photo& p = test::palm_island();  // 768 x 512
    const Frame full = test::render_at(p, sun_at(10.0, 5.0));
    for (int scale : {2, 4}) {
        INFO("scale " << scale);
        RelightSettings s = sun_at(10.0, 5.0);
        s.quality.scale = scale;
        const Frame f = test::render_at(p, s);
        REQUIRE(f.image.width() == 768 / scale);
        REQUIRE(f.image.height() == 512 / scale);
        CHECK(f.sun_elevation_deg == full.sun_elevation_deg);
        // (A sunless photo's guessed sun comes from its sky's mean colour, a little different
        // at each scale.)
        CHECK(f.transfer_t == Approx(full.transfer_t).margin(1e-3));
        // The same picture: every pass works at the reduced size from the same plan inputs.
        // Measured (palm island, sun at 10 degrees): half 34.7 / 30.4 dB sky / ground,
        // quarter 29.1 / 24.3 dB (the quarter frame is 192 x 128: the blend has fewer levels
        // and the 1/4-size maps are 48 x 32). A quarter frame whose sun disc covered no pixel
        // centre counted it as unoccluded: 21.4 / 17.8 dB. With the photo's clouds relit by
        // the volume (keep, a structureless slab lit through the mask's shape): half 30.4 /
        // 28.5, quarter 26.8 / 22.8 dB (the light follows the mask's outline, whose edges move
        // at each scale, most where the analysis cut grey blocks out of the tall cloud).
        const ImageF ref = imaging::downsample(full.image, scale, ExecContext());
        const ImageF alpha = imaging::downsample(p.scene.sky_alpha, scale, ExecContext());
        const double sky_db = test::psnr(f.image, ref, alpha, true), ground_db = test::psnr(f.image, ref, alpha, false);
        INFO("PSNR sky " << sky_db << " dB, ground " << ground_db << " dB");
        CHECK(sky_db >= (scale == 2 ? 29.5 : 25.5));
        CHECK(ground_db >= (scale == 2 ? 28.0 : 22.0));
        // The HDR frame keeps its brightness off the sun disc (values clamped at 1, the
        // disc's pixels are 10^5 times the sky): mean within 7 % (quarter: 3.4 % measured,
        // 5.4 % with the volume's keep).
        const ImageF ref_hdr = imaging::downsample(full.hdr, scale, ExecContext());
        double a = 0, b = 0;
        for (std::size_t i = 0; i < ref_hdr.data().size(); ++i) {
            a += std::min(f.hdr.data()[i], 1.0f);
            b += std::min(ref_hdr.data()[i], 1.0f);
        }
        CHECK(a == Approx(b).epsilon(0.07));
    }
    // A pixel placement is in photo pixels at any scale.
    RelightSettings px;
    px.sun.placement = SunPlacement::pixel;
    px.sun.x_px = 150;
    px.sun.y_px = 60;
    const Frame a = test::render_at(p, px);
    px.quality.scale = 2;
    const Frame b = test::render_at(p, px);
    CHECK(b.sun_elevation_deg == Approx(a.sun_elevation_deg).margin(1e-9));
    CHECK(b.sun_azimuth_deg == Approx(a.sun_azimuth_deg).margin(1e-9));
}

TEST_CASE("a plan is made for one quality scale: other scales are refused", "[render][passes][quality][bad]") {
    const atmosphere::Sky sky(test::default_luts());
    RelightSettings s;
    s.quality.scale = 3;
    CHECK(validate(s).code() == StatusCode::invalid_argument);
    s.quality.scale = 2;
    RelightPlan plan;
    REQUIRE(make_plan(test::palm_island().img.rgb, test::palm_island().scene, sky, s, ExecContext(), plan, nullptr, &test::cloud_resources()).is_ok());
    Frame f;
    s.quality.scale = 1;
    CHECK(relight(plan, s, ExecContext(), f).code() == StatusCode::invalid_argument);
    s.quality.scale = 2;
    CHECK(relight(plan, s, ExecContext(), f).is_ok());
}

TEST_CASE("a scene at a reduced scale: maps box-averaged, binary maps binary, positions divided", "[render][quality]") {
    analysis::Scene sc;
    sc.width = 9;
    sc.height = 6;
    sc.sky_mask = ImageF(9, 6, 1, 0.0f);
    sc.sky_alpha = ImageF(9, 6, 1, 0.0f);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 9; ++x) {
            sc.sky_mask.at(x, y, 0) = 1.0f;
            sc.sky_alpha.at(x, y, 0) = y == 2 ? 0.5f : 1.0f;
        }
    sc.sun.present = true;
    sc.sun.x = 4.5;
    sc.sun.y = 1.0;
    sc.sun.radius_px = 3.0;
    sc.sun.area_px = 28;
    sc.horizon.y_left_px = 3.0;
    sc.horizon.y_right_px = 4.0;
    sc.camera.vfov_deg = 60.0;
    const analysis::Scene half = scene_at_scale(sc, 2, ExecContext());
    CHECK(half.width == 5);  // partial blocks kept
    CHECK(half.height == 3);
    CHECK(half.sky_alpha.width() == 5);
    CHECK(half.sky_alpha.at(0, 0, 0) == Approx(1.0f));
    CHECK(half.sky_alpha.at(0, 1, 0) == Approx(0.25f));  // rows 2 (0.5) and 3 (0)
    for (float v : half.sky_mask.data()) CHECK((v == 0.0f || v == 1.0f));
    CHECK(half.sky_mask.at(0, 1, 0) == 1.0f);  // a half-sky block stays sky
    CHECK(half.sun.x == Approx(2.25));
    CHECK(half.sun.radius_px == Approx(1.5));
    CHECK(half.sun.area_px == 7);
    CHECK(half.horizon.y_right_px == Approx(2.0));
    CHECK(half.camera.vfov_deg == 60.0);
    CHECK(half.cloud_mask.empty());  // absent maps stay absent
}

TEST_CASE("the sun disc and the moved glare can be left out", "[render][passes]") {
    const test::Photo& p = test::palm_island();
    RelightSettings s;
    s.sun.placement = SunPlacement::pixel;
    s.sun.x_px = 150;  // in the sky
    s.sun.y_px = 60;
    const Frame with = test::render_at(p, s);
    s.sun.disc = false;
    const Frame without = test::render_at(p, s);
    double disc = 0, none = 0;
    for (float v : with.aovs.at("sun").data()) disc += v;
    for (float v : without.aovs.at("sun").data()) none += v;
    CHECK(disc > 0.0);
    CHECK(none == 0.0);
    // Only the disc changed in the HDR frame: away from it the frames agree exactly (the
    // display frames differ a little: the disc counts in the tone map's log-average).
    CHECK(with.hdr.at(600, 400, 0) == without.hdr.at(600, 400, 0));
    CHECK(with.hdr.at(20, 20, 2) == without.hdr.at(20, 20, 2));
    CHECK(with.hdr.at(150, 60, 0) > without.hdr.at(150, 60, 0));
}

TEST_CASE("sunshift passes lists the frame's passes in order, as text and JSON", "[render][passes][cli]") {
    const std::vector<PassDescription> list = frame_passes();
    const test::RunResult j = test::run_cli("passes --json");
    REQUIRE(j.exit_code == 0);
    const auto parsed = nlohmann::json::parse(j.out);
    REQUIRE(parsed.size() == list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
        CHECK(parsed[i]["name"] == list[i].name);
        CHECK(parsed[i]["inputs"]["sun"].size() == list[i].sun_inputs.size());
    }
    const test::RunResult t = test::run_cli("passes");
    REQUIRE(t.exit_code == 0);
    CHECK(t.out.find(" 1. Sun placement") != std::string::npos);
    CHECK(t.out.find("Laplacian blend  [6.3") != std::string::npos);
}
