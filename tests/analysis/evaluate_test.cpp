// Scores of the analysis against ground truth: the metrics in closed form, and `sunshift
// evaluate` on the ground truth shipped in tests/data/groundtruth.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include <sunshift/analysis/evaluate.h>

#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::analysis;

namespace {
// The folder of a ground-truth set shipped in tests/data/groundtruth.
std::string truth_set(const char* name) {
    return (std::filesystem::path(SUNSHIFT_TEST_SOURCE_DIR) / "data" / "groundtruth" / name).string();
}

// `sunshift evaluate --json -q FLAGS SET`, which must succeed, parsed.
nlohmann::json evaluate_json(const char* set, const std::string& flags = "") {
    const test::RunResult r = test::run_cli("evaluate --json -q " + flags + " " + test::quote(truth_set(set)));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return nlohmann::json::parse(r.out);
}
}  // namespace

TEST_CASE("mask IoU and agreement of known shapes", "[analysis][evaluate]") {
    // a: columns 0-5 of a 10 x 4 image; b: columns 3-9. Intersection 3 x 4, union 10 x 4.
    ImageF a(10, 4, 1, 0.0f), b(10, 4, 1, 0.0f), within(10, 4, 1, 0.0f);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 10; ++x) {
            a.at(x, y, 0) = x < 6 ? 1.0f : 0.0f;
            b.at(x, y, 0) = x >= 3 ? 1.0f : 0.0f;
            within.at(x, y, 0) = y < 2 ? 1.0f : 0.0f;
        }
    CHECK(mask_iou(a, b) == Approx(12.0 / 40.0));
    CHECK(mask_iou(a, a) == 1.0);
    CHECK(mask_iou(ImageF(3, 3, 1, 0.0f), ImageF(3, 3, 1, 0.0f)) == 1.0);  // nothing in either
    // Agreement: columns 3-5 both in, none both out: 3 of 10 per row, the same within rows 0-1.
    CHECK(mask_agreement(a, b) == Approx(0.3));
    CHECK(mask_agreement(a, b, within) == Approx(0.3));
    CHECK(mask_agreement(a, a, within) == 1.0);
}

TEST_CASE("a three-level truth mask scores only its black and white pixels", "[analysis][evaluate]") {
    // truth: columns 0-3 clear (0), 4-5 unscored (mid-grey), 6-9 cloud (1); within: rows 0-2.
    ImageF truth(10, 4, 1, 0.0f), within(10, 4, 1, 0.0f), estimate(10, 4, 1, 0.0f);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 10; ++x) {
            truth.at(x, y, 0) = x < 4 ? 0.0f : x < 6 ? 128.0f / 255.0f : 1.0f;
            within.at(x, y, 0) = y < 3 ? 1.0f : 0.0f;
            estimate.at(x, y, 0) = x >= 3 ? 1.0f : 0.0f;  // wrong at column 3 and in the grey band
        }
    const ImageF scored = scored_pixels(truth, within);
    double n = 0;
    for (float v : scored.data()) n += v;
    CHECK(n == 8 * 3);
    CHECK(scored.at(4, 0, 0) == 0.0f);
    CHECK(scored.at(0, 3, 0) == 0.0f);
    CHECK(scored_pixels(truth).at(0, 3, 0) == 1.0f);
    // Column 3 is the one scored error of 8 per row; the grey band's disagreement is not counted.
    CHECK(mask_agreement(estimate, truth, scored) == Approx(7.0 / 8.0));
    // Unmasked, the grey (128/255 > 0.5) would count as cloud: 9 of 10 agree.
    CHECK(mask_agreement(estimate, truth, within) == Approx(9.0 / 10.0));
}

TEST_CASE("horizon errors: roll as lines (modulo 180 degrees), height at the centre column", "[analysis][evaluate]") {
    Line level, tilted;
    level.intercept_px = 100.0;
    tilted.slope = std::tan(30.0 * 3.14159265358979 / 180.0);
    tilted.intercept_px = 100.0 - tilted.slope * 200.0;  // crosses y = 100 at x = 200
    HorizonError e = horizon_error(tilted, level, 400, 300);
    CHECK(e.roll_deg == Approx(30.0));
    CHECK(e.mid_height == Approx(0.0).margin(1e-12));
    Line lower = level;
    lower.intercept_px = 130.0;
    e = horizon_error(lower, level, 400, 300);
    CHECK(e.roll_deg == 0.0);
    CHECK(e.mid_height == Approx(0.1));
    CHECK(e.mid_height_signed == Approx(0.1));  // the estimate lies below the truth
    CHECK(horizon_error(level, lower, 400, 300).mid_height_signed == Approx(-0.1));
    // -80 and +80 degrees are 20 degrees apart as lines.
    Line a, b;
    a.slope = std::tan(-80.0 * 3.14159265358979 / 180.0);
    b.slope = std::tan(80.0 * 3.14159265358979 / 180.0);
    CHECK(horizon_error(a, b, 100, 100).roll_deg == Approx(20.0));
    // The scene's horizon: its crossings of x = 0 and x = width.
    Scene sc;
    sc.width = 200;
    sc.horizon.y_left_px = 50.0;
    sc.horizon.y_right_px = 250.0;
    CHECK(horizon_line(sc).roll_deg() == Approx(45.0));
    CHECK(horizon_line(sc).y_at(100.0) == Approx(150.0));
}

TEST_CASE("summaries: mean, median of odd and even counts, nearest-rank p90", "[analysis][evaluate]") {
    const Summary s = summarise({5, 1, 4, 2, 3});
    CHECK(s.n == 5);
    CHECK(s.mean == Approx(3.0));
    CHECK(s.median == 3.0);
    CHECK(s.p90 == 5.0);
    CHECK(s.min == 1.0);
    CHECK(s.max == 5.0);
    CHECK(summarise({1, 2, 3, 4}).median == Approx(2.5));
    std::vector<double> ten;
    for (int i = 1; i <= 10; ++i) ten.push_back(i);
    CHECK(summarise(ten).p90 == 9.0);
    CHECK(summarise({}).n == 0);
}

TEST_CASE("sunshift evaluate scores the shipped UAV ground truth", "[analysis][evaluate][cli]") {
    const std::string dir = truth_set("uav");
    const auto j = evaluate_json("uav");
    REQUIRE(j["images"].size() == 3);
    for (const auto& im : j["images"]) {
        INFO(im["name"]);
        // Every frame's sky is found well (0.91-0.99 today; 0.89-0.965 before the haze band
        // joined the ground) and its roll within 8 degrees (24, 55 and 5 degree rolls: 0.2,
        // 7.0 and 0.3 degrees off today; the 55 degree one was 55 off before the sky path and
        // the loose line test).
        CHECK(im["sky_iou"].get<double>() >= 0.90);
        CHECK(im["roll_error_deg"].get<double>() <= 8.0);
        CHECK(im["cloud_accuracy"].is_null());  // no cloud truth in this set
        CHECK(!im["sky_only_split"].get<bool>());
    }
    CHECK(j["summary"]["sky_iou"]["n"] == 3);
    CHECK(j["summary"]["roll_error_deg"]["median"].get<double>() <= 1.0);
    CHECK(j["summary"]["sky_iou"]["mean"].get<double>() >= 0.95);
    // Without the haze band the hazy hills' band is sky: the mean falls (0.934 against 0.963).
    CHECK(evaluate_json("uav", "--no-sky-haze")["summary"]["sky_iou"]["mean"].get<double>() <
          j["summary"]["sky_iou"]["mean"].get<double>() - 0.01);
    // Bad folders: a clear error naming them.
    const test::RunResult bad = test::run_cli("evaluate " + test::quote(dir + "/images"));
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find("no images/ folder") != std::string::npos);
}

TEST_CASE("sunshift evaluate scores the shipped landscape sky ground truth", "[analysis][evaluate][cli]") {
    // Six hand-checked sky masks at 640 px wide (tests/data/groundtruth/landscapes/README.md).
    // Today: the sunset ridge 0.998 (0.387 before its black ground was taken for a
    // silhouette: the dark cumulus bank, textured at 640 px, was ground), the midday plain
    // 0.996, the example's hazy ridge 0.985 (its glare over the ridge taken for sky) and palm
    // island 0.925 (the pale band of sky under the cloud bases, above the sea horizon, is
    // ground: the walks end in the cloud bases' texture and the sweep's skyline bounds them).
    // Two whose distant land the blue reset let into the sky, until the land band cut it:
    // the bright-cloud lake 0.963 (0.806: its far range, lake and snow field were sky) and the
    // autumn-trees ridge 0.940 (0.420: its grey rock face was sky).
    const auto j = evaluate_json("landscapes");
    REQUIRE(j["images"].size() == 6);
    std::map<std::string, nlohmann::json> by_name;
    for (const auto& im : j["images"]) by_name[im["name"].get<std::string>()] = im;
    CHECK(by_name["sun_visible_midday_clear_01.jpg"]["sky_iou"].get<double>() >= 0.98);
    CHECK(by_name["sunset_sun_low_mountains.jpg"]["sky_iou"].get<double>() >= 0.97);
    CHECK(by_name["cumulus_sea_palm_island_01.jpg"]["sky_iou"].get<double>() >= 0.90);
    CHECK(by_name["sunset_sun_behind_ridge_clouds_01.jpg"]["sky_iou"].get<double>() >= 0.97);
    CHECK(by_name["sun_glare_bright_clouds_mountain_lake_01.jpg"]["sky_iou"].get<double>() >= 0.93);
    CHECK(by_name["partly_cloudy_mountains_autumn_trees_01.jpg"]["sky_iou"].get<double>() >= 0.90);
    CHECK(j["summary"]["sky_iou"]["mean"].get<double>() >= 0.95);
    // The two level horizons (the sea's, the plain's): roll within half a degree; the palm
    // island's height is the cloud bases' skyline, 4.5 % of the height above the sea.
    for (const char* name : {"cumulus_sea_palm_island_01.jpg", "sun_visible_midday_clear_01.jpg"}) {
        INFO(name);
        CHECK(by_name[name]["roll_error_deg"].get<double>() <= 0.5);
    }
    CHECK(by_name["sun_visible_midday_clear_01.jpg"]["mid_height_error"].get<double>() <= 0.01);
    CHECK(by_name["cumulus_sea_palm_island_01.jpg"]["mid_height_error"].get<double>() <= 0.06);
    CHECK(j["summary"]["sky_iou"]["n"] == 6);
    CHECK(j["summary"]["roll_error_deg"]["n"] == 2);
    CHECK(j["summary"]["cloud_accuracy"]["n"] == 0);  // sky truth only
}

TEST_CASE("sunshift evaluate scores the shipped cloud ground truth", "[analysis][evaluate][cli]") {
    // Six hand-checked cloud masks (tests/data/groundtruth/clouds/README.md). Today: glare
    // 0.996, palm island 0.947 (0.727 while the sky mask called its cumulus blocks ground),
    // lighthouse 0.999 (0.927 while its house's red roofs were sky), kite 0.898 (0.826 while
    // the texture correction took texture in the deep blue's own colour for cloud), the dusk
    // cumulus 0.830 (0.346 while its dark banks were ground: sky_extend.cpp's cloud_below)
    // and the rays' dark deck 0.808 (0.357 before the shade correction); mean 0.913.
    const auto j = evaluate_json("clouds");
    REQUIRE(j["images"].size() == 6);
    std::map<std::string, double> acc;
    std::map<std::string, bool> split;
    for (const auto& im : j["images"]) {
        REQUIRE(!im["cloud_accuracy"].is_null());
        acc[im["name"].get<std::string>()] = im["cloud_accuracy"].get<double>();
        split[im["name"].get<std::string>()] = im["sky_only_split"].get<bool>();
    }
    CHECK(acc["sky_only_sun_glare_behind_cumulus_01.jpg"] >= 0.97);
    CHECK(acc["scattered_clouds_lighthouse_sea_01.jpg"] >= 0.90);
    CHECK(acc["sky_only_cirrus_cumulus_kite_01.jpg"] >= 0.86);
    CHECK(acc["cumulus_sea_palm_island_01.jpg"] >= 0.91);
    CHECK(acc["sky_only_sun_behind_clouds_rays_01.jpg"] >= 0.76);
    CHECK(acc["sky_only_dusk_cumulus_01.jpg"] >= 0.79);
    CHECK(j["summary"]["cloud_accuracy"]["mean"].get<double>() >= 0.89);
    CHECK(!split["sky_only_dusk_cumulus_01.jpg"]);
    CHECK(!split["sky_only_sun_glare_behind_cumulus_01.jpg"]);
    CHECK(!split["sky_only_cirrus_cumulus_kite_01.jpg"]);
    CHECK(!split["sky_only_sun_behind_clouds_rays_01.jpg"]);
    CHECK(j["summary"]["cloud_accuracy"]["n"] == 6);
    CHECK(j["summary"]["sky_iou"]["n"] == 4);  // the two landscapes have no sky mask
    // The texture correction costs little here: no photo loses more than 0.02 to it (the
    // dusk cumulus 0.830 against 0.845 without). It helped the lighthouse's small
    // low-contrast cumulus (0.927 against 0.825) while the house's roofs were sky and split
    // HYTA's histogram; with them ground (the land band) the lighthouse scores 0.999 either
    // way. Its synthetic cases are in clouds_test.cpp.
    const auto plain_j = evaluate_json("clouds", "--no-cloud-texture");  // named: the loop must not outlive it
    for (const auto& im : plain_j["images"]) {
        INFO(im["name"].get<std::string>());
        CHECK(acc[im["name"].get<std::string>()] >= im["cloud_accuracy"].get<double>() - 0.02);
    }
    // The shade correction: the rays' dark deck, as blue as the sky, is clear sky without it.
    const auto no_shade_j = evaluate_json("clouds", "--no-cloud-shade");
    for (const auto& im : no_shade_j["images"])
        if (im["name"] == "sky_only_sun_behind_clouds_rays_01.jpg")
            CHECK(im["cloud_accuracy"].get<double>() < acc["sky_only_sun_behind_clouds_rays_01.jpg"] - 0.2);
}
