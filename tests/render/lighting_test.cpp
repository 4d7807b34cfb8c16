// The lighting passes (shadows, shafts, flare: src/render/passes/, plan/lighting.cpp): light
// shafts against a synthetic ridge, the existing-shadow rule in closed form, an unmoved sun
// changing nothing, determinism, the CLI flags, and small goldens of each effect on a real
// photo of a sun setting behind a ridge.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/sky.h>
#include <sunshift/io/image_io.h>

#include "atmosphere/atmosphere_fixture.h"
#include "lighting/lighting_fixture.h"
#include "render/plan/lighting.h"
#include "render/render_fixture.h"
#include "support/image_compare.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::render;

namespace {

using test::sun_at;

using test::same_bits;

// A plan holding just what the shafts read, for a synthetic scene.
struct ShaftRig {
    test::SyntheticScene scene;
    analysis::Scene sc;
    RelightPlan::Data p;
    atmosphere::Sky sky{test::default_luts()};

    explicit ShaftRig(bool ridge) {
        scene.camera.pitch_deg = 5.0;
        scene.wall = ridge;
        scene.wall_y = 5000.0;
        scene.wall_half = 50000.0;
        scene.wall_height = 700.0;
        scene.notch_x = 0.0;
        scene.notch_half = 300.0;
        scene.far_m = 20000.0;
        scene.build();
        sc.width = scene.w;
        sc.height = scene.h;
        sc.sky_alpha = scene.alpha;
        sc.depth = scene.depth;
        p.w = scene.w;
        p.h = scene.h;
        p.scene = &sc;
        p.sky = &sky;
        p.camera = scene.pinhole();
        p.camera_pos = glm::dvec3(0.0, 0.0, sky.luts().model.bottom_radius + scene.eye_m);
        p.geometry = lighting::reconstruct(sc.depth, sc.sky_alpha, p.camera, ExecContext());
        p.shaft_step = 4;
        p.shaft_far_m = std::max(1000.0, 1.05 * p.geometry.far_m);
    }
    // The shafts' kept fraction (green) at the node of direction (az, el).
    float keep_at(const ImageF& keep, double az, double el) const {
        double px, py;
        REQUIRE(p.camera.project(direction_from_az_el(az, el), px, py));
        const int i = std::clamp(int(px) / p.shaft_step, 0, keep.width() - 1), j = std::clamp(int(py) / p.shaft_step, 0, keep.height() - 1);
        return keep.at(i, j, 1);
    }
};

}  // namespace

TEST_CASE("light shafts: none without an occluder, and a ridge the sun set behind dims its halo, a notch lets a shaft through",
          "[render][lighting][shafts]") {
    const glm::dvec3 sun = direction_from_az_el(0.0, 4.0);  // behind the 8-degree ridge
    const lighting::ShaftSettings st;
    // Flat ground only: nothing between the air and the sun.
    ShaftRig open(false);
    const lighting::ShadowMap open_map(open.p.geometry, sun, lighting::ShadowSettings{}, ExecContext());
    const ImageF k_open = shaft_keep(open.p, sun, &open_map, nullptr, st, 0, 0, ExecContext());
    float lo = 1.0f;
    for (int j = 0; j < k_open.height(); ++j)
        for (int i = 0; i < k_open.width(); ++i) lo = std::min(lo, k_open.at(i, j, 1));
    CHECK(lo > 0.999f);

    ShaftRig ridge(true);
    const lighting::ShadowMap map(ridge.p.geometry, sun, lighting::ShadowSettings{}, ExecContext());
    const ImageF k = shaft_keep(ridge.p, sun, &map, nullptr, st, 0, 0, ExecContext());
    // Just above the ridge beside the notch the near air is in the ridge's shadow: the halo
    // there loses part of its light; far above the ridge the view ray leaves the shadow fast.
    const float beside = ridge.keep_at(k, 8.0, 9.0), high = ridge.keep_at(k, 8.0, 30.0);
    INFO("beside the notch " << beside << ", high above " << high);
    CHECK(beside < 0.97f);
    CHECK(high > beside);
    // The notch's shaft: above it the air is lit, brighter than beside it at the same height.
    const float through = ridge.keep_at(k, 0.0, 9.0);
    INFO("through the notch " << through);
    CHECK(through > beside + 0.01f);
    // Determinism: the same bits for any thread count.
    const ImageF k1 = shaft_keep(ridge.p, sun, &map, nullptr, st, 0, 0, ExecContext(ExecSettings{1, 64, 0}));
    CHECK(same_bits(k, k1));
    // Down to the horizon: a sun half a degree up behind the ridge still has shafts.
    const glm::dvec3 low = direction_from_az_el(0.0, 0.5);
    const lighting::ShadowMap low_map(ridge.p.geometry, low, lighting::ShadowSettings{}, ExecContext());
    const ImageF kl = shaft_keep(ridge.p, low, &low_map, nullptr, st, 0, 0, ExecContext());
    CHECK(ridge.keep_at(kl, 8.0, 9.0) < 0.995f);
    CHECK(ridge.keep_at(kl, 0.0, 9.0) > ridge.keep_at(kl, 8.0, 9.0));
}

TEST_CASE("existing shadows: lit at both suns takes the global gain, shadowed at both the sky's change only, a new shadow loses the sun",
          "[render][lighting][shadows]") {
    // Direct sun d and sky k per sun (one channel), the disc fully visible at both.
    const float d0 = 8.0f, k0 = 2.0f, d1 = 3.0f, k1 = 1.5f, max_k = 6.0f;
    const float inv_global = (d0 + k0) / (d1 + k1);
    const float G = (d1 + k1) / (d0 + k0);  // the global gain
    // Lit at both: the global gain (factor 1).
    CHECK(shadow_gain_factor(d0, k0, d1, k1, 1, 1, inv_global, max_k) == Approx(1.0f));
    // Shadowed at both: only the sky's change, K1 / K0 (never darkened twice by the sun's loss).
    CHECK(G * shadow_gain_factor(d0, k0, d1, k1, 0, 0, inv_global, max_k) == Approx(k1 / k0));
    CHECK(k1 / k0 > G);
    // Lit then, shadowed now: the new light is the sky's, K1 / (D0 + K0) < G.
    CHECK(G * shadow_gain_factor(d0, k0, d1, k1, 1, 0, inv_global, max_k) == Approx(k1 / (d0 + k0)));
    // Shadowed then, lit now: gains the sun, (D1 + K1) / K0, at most max_k over the global.
    CHECK(G * shadow_gain_factor(d0, k0, d1, k1, 0, 1, inv_global, max_k) == Approx((d1 + k1) / k0));
    CHECK(shadow_gain_factor(20, 0.5f, 20, 0.5f, 0, 1, 1, max_k) == Approx(max_k));
    // Partly: monotonic in the new visibility.
    float prev = 0;
    for (float v : {0.0f, 0.25f, 0.5f, 1.0f}) {
        const float f = shadow_gain_factor(d0, k0, d1, k1, 0.5f, v, inv_global, max_k);
        CHECK(f > prev);
        prev = f;
    }
}

TEST_CASE("lighting: an unmoved sun with shadows and shafts gives the frame without them, bit for bit, and moved, the same bits for any threads",
          "[render][lighting][determinism]") {
    const test::Photo p = test::downsized_photo("sunset_sun_behind_ridge_clouds_01.jpg", 4);
    RelightSettings base;  // the original sun
    const Frame plain = test::render_at(p, base);
    RelightSettings fx = base;
    fx.lighting.shadows = fx.lighting.shafts = true;
    const Frame with = test::render_at(p, fx);
    CHECK(same_bits(plain.image, with.image));
    // Moved: shadows and shafts change the frame; threads 1 and 2 agree.
    RelightSettings moved = sun_at(1.0, -25.0);
    moved.lighting.shadows = moved.lighting.shafts = moved.lighting.flare = true;
    const Frame a = test::render_at(p, moved, ExecContext(ExecSettings{1, 64, 0}));
    const Frame b = test::render_at(p, moved, ExecContext(ExecSettings{2, 16, 0}));
    CHECK(same_bits(a.image, b.image));
    RelightSettings moved_plain = sun_at(1.0, -25.0);
    const Frame c = test::render_at(p, moved_plain);
    CHECK(!same_bits(a.image, c.image));
    // A plan made without shadows refuses a frame that wants them.
    const atmosphere::Sky sky(test::default_luts());
    RelightPlan plan;
    REQUIRE(make_plan(p.img.rgb, p.scene, sky, base, ExecContext(), plan, nullptr, &test::cloud_resources()).is_ok());
    Frame f;
    CHECK(relight(plan, fx, ExecContext(), f).code() == StatusCode::invalid_argument);
}

TEST_CASE("golden: shadows, light shafts and the lens flare of a sun setting behind a ridge", "[render][golden][lighting]") {
    const test::Photo p = test::downsized_photo("sunset_sun_behind_ridge_clouds_01.jpg", 4);
    const auto dir = test::output_dir("relit_effects");
    struct Case {
        const char* name;
        bool shadows, shafts, flare;
        double el, az;
    };
    for (const Case& c : {Case{"shadows.png", true, false, false, 12.0, -30.0}, Case{"shafts.png", false, true, false, 0.5, -5.0},
                          Case{"flare.png", false, false, true, 8.0, -10.0}}) {
        INFO(c.name);
        RelightSettings s = sun_at(c.el, c.az);
        s.lighting.shadows = c.shadows;
        s.lighting.shafts = c.shafts;
        s.lighting.flare = c.flare;
        const Frame f = test::render_at(p, s, ExecContext(ExecSettings{2, 64, 0}));
        io::WriteSettings ws;
        ws.dither = false;
        const auto out = dir / c.name;
        REQUIRE(io::write_image(out.string(), f.image, nullptr, ws).is_ok());
        const auto outcome = test::compare_with_golden("relit_effects", c.name, out);
        INFO(outcome.report);
        CHECK(outcome.passed);
    }
}

TEST_CASE("sunshift render --effects: every effect timed, bad lighting flags refused", "[render][lighting][cli][bad]") {
    test::TempDir tmp;
    const std::string photo = test::photo("sunset_sun_behind_ridge_clouds_01.jpg").string();
    const std::string out = " -o '" + (tmp / "fx.png").string() + "'";
    auto r = test::run_cli("render '" + photo + "' --sun-delta -2,-10 --scale 4 --effects all --timings" + out);
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    for (const char* row : {"Shadows: shadow map", "Shadows: lookups", "Light shafts: march", "Lens flare", "Plan: lighting"})
        CHECK(r.out.find(row) != std::string::npos);
    CHECK(std::filesystem::exists(tmp / "fx.png"));
    // --preview and --scale 0.25 are the same quarter frame (bit for bit), --scale 4 too.
    r = test::run_cli("render '" + photo + "' --sun-delta -2,-10 --preview --effects all -o '" + (tmp / "p.exr").string() + "'");
    REQUIRE(r.exit_code == 0);
    r = test::run_cli("render '" + photo + "' --sun-delta -2,-10 --scale 0.25 --effects all -o '" + (tmp / "q.exr").string() + "'");
    REQUIRE(r.exit_code == 0);
    io::LoadedImage a, b;
    REQUIRE(io::read_image((tmp / "p.exr").string(), a).is_ok());
    REQUIRE(io::read_image((tmp / "q.exr").string(), b).is_ok());
    CHECK(a.rgb.width() == 600);
    CHECK(same_bits(a.rgb, b.rgb));
    for (const std::string& flags : std::vector<std::string>{"--effects some", "--shadows --no-shadows", "--shadow-map 10",
                                                             "--scale 0.3", "--preview --scale 0.5",
                                                             "--flare-blades 2", "--shaft-steps 1000", "--shadow-pcf 9"}) {
        INFO(flags);
        r = test::run_cli("render '" + photo + "' " + flags + " -o '" + (tmp / "bad.png").string() + "'");
        CHECK(r.exit_code == 1);
        CHECK(!std::filesystem::exists(tmp / "bad.png"));
    }
}
