// Scene bundle: round trip, edits honoured, bad bundles refused; statistics; the colour
// space of the transfer.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/color.h>
#include <sunshift/io/image_io.h>

#include "analysis/analysis_fixture.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::analysis;
namespace fs = std::filesystem;

TEST_CASE("l-alpha-beta round trip and Reinhard's decorrelated axes", "[analysis][color]") {
    for (const auto& c : {std::array{0.2, 0.4, 0.8}, std::array{1.0, 1.0, 1.0}, std::array{0.9, 0.3, 0.05}}) {
        double lab[3], back[3];
        rgb_to_lab(c.data(), lab);
        lab_to_rgb(lab, back);
        for (int i = 0; i < 3; ++i) CHECK(back[i] == Approx(c[std::size_t(i)]).epsilon(1e-9));
    }
    // Achromatic LMS (L = M = S) has alpha = beta = 0.
    double lab[3];
    const double rgb[3] = {1.0, 1.0, 1.0};  // Reinhard's matrix rows sum to 1
    rgb_to_lab(rgb, lab);
    CHECK(lab[1] == Approx(0.0).margin(1e-3));
    CHECK(lab[2] == Approx(0.0).margin(1e-3));
}

TEST_CASE("colour statistics: alpha-weighted means and lab moments, deterministic", "[analysis][color][determinism]") {
    ImageF img(130, 70, 3), alpha(130, 70, 1), sun(130, 70, 1, 0.0f);
    for (int y = 0; y < 70; ++y)
        for (int x = 0; x < 130; ++x) {
            const bool sky = y < 30;
            float* p = img.pixel(x, y);
            p[0] = sky ? 0.2f : 0.1f;
            p[1] = sky ? 0.3f : 0.2f;
            p[2] = sky ? (x % 2 ? 0.6f : 0.8f) : 0.05f;
            alpha.at(x, y, 0) = sky ? 1.0f : 0.0f;
        }
    sun.at(5, 5, 0) = 1.0f;
    const ColorStats a = color_statistics(img, alpha, sun, ExecContext(ExecSettings{1, 16, 0}));
    const ColorStats b = color_statistics(img, alpha, sun, ExecContext(ExecSettings{2, 64, 0}));
    CHECK(a.sky_mean == b.sky_mean);
    CHECK(a.sky_lab_std == b.sky_lab_std);
    CHECK(a.sky_mean[0] == Approx(0.2));
    CHECK(a.sky_mean[2] == Approx(0.7));
    CHECK(a.foreground_mean[1] == Approx(0.2));
    // lab std of a two-valued sky (half 0.6, half 0.8 blue): |lab(c1) - lab(c2)| / 2 per axis.
    double l1[3], l2[3];
    const double c1[3] = {0.2, 0.3, 0.6}, c2[3] = {0.2, 0.3, 0.8};
    rgb_to_lab(c1, l1);
    rgb_to_lab(c2, l2);
    for (int i = 0; i < 3; ++i) CHECK(a.sky_lab_std[std::size_t(i)] == Approx(std::fabs(l1[i] - l2[i]) / 2).epsilon(1e-6));
    CHECK(a.sun_power == Approx(luminance(img.pixel(5, 5)) / (130.0 * 70.0)));
}

namespace {
// Analyse a small synthetic photo written to disk, into `dir`.
Scene analyse_synthetic(const fs::path& photo, const fs::path& dir) {
    const ImageF display = test::synthetic_landscape(160, 120, [](double x) { return 50 + 10 * std::sin(x / 20); });
    io::WriteSettings ws;
    ws.dither = false;
    REQUIRE(io::write_image(photo.string(), test::to_linear(display), nullptr, ws).is_ok());
    io::LoadedImage img;
    REQUIRE(io::read_image(photo.string(), img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
    REQUIRE(save_scene(dir.string(), sc, img.rgb).is_ok());
    return sc;
}
}  // namespace

TEST_CASE("scene bundle round trip: edited horizon and maps are honoured", "[analysis][bundle]") {
    test::TempDir tmp;
    const Scene sc = analyse_synthetic(tmp / "photo.png", tmp / "scene");
    for (const char* f : {"scene.json", "sky_mask.png", "sky_alpha.png", "sun_mask.png", "cloud_binary.png",
                          "cloud_mask.png", "depth.exr", "depth_refined.exr", "overlay.png"})
        CHECK(fs::exists(tmp / "scene" / f));
    Scene back;
    REQUIRE(load_scene((tmp / "scene").string(), back).is_ok());
    CHECK(back.width == 160);
    CHECK(back.photo_hash == sc.photo_hash);
    CHECK(back.sky_mask == sc.sky_mask);
    CHECK(back.horizon.theta_deg == Approx(sc.horizon.theta_deg).margin(1e-9));
    CHECK(back.camera.pitch_deg == Approx(sc.camera.pitch_deg).margin(1e-9));
    CHECK(back.sun.candidate_x == sc.sun.candidate_x);
    CHECK(back.sun.candidate_y == sc.sun.candidate_y);
    for (std::size_t i = 0; i < sc.depth.size(); ++i) REQUIRE(back.depth.data()[i] == sc.depth.data()[i]);
    for (std::size_t c = 0; c < 3; ++c) {
        CHECK(back.stats.sky_lab_mean[c] == Approx(sc.stats.sky_lab_mean[c]).margin(1e-12));
        CHECK(back.stats.sky_lab_std[c] == Approx(sc.stats.sky_lab_std[c]).margin(1e-12));
        CHECK(back.stats.sky_mean[c] == Approx(sc.stats.sky_mean[c]).margin(1e-12));
    }
    CHECK(back.stats.sky_lab_std[0] > 0.0);
    // 16-bit soft maps: within one code.
    for (std::size_t i = 0; i < sc.cloud_mask.size(); ++i)
        REQUIRE(std::fabs(back.cloud_mask.data()[i] - sc.cloud_mask.data()[i]) <= 1.0f / 65535.0f);

    // Hand edits: move the horizon's crossings; paint a cloud mask.
    nlohmann::json j;
    { std::ifstream in(tmp / "scene" / "scene.json"); j = nlohmann::json::parse(in); }
    j["horizon"]["y_left_px"] = 40.0;
    j["horizon"]["y_right_px"] = 60.0;
    j["sun"]["candidate_x_px"] = 12.5;
    { std::ofstream out(tmp / "scene" / "scene.json"); out << j.dump(2); }
    {
        auto out = OIIO::ImageOutput::create("png");
        OIIO::ImageSpec spec(160, 120, 1, OIIO::TypeDesc::UINT16);
        std::vector<std::uint16_t> painted(160 * 120, 65535);
        REQUIRE(out->open((tmp / "scene" / "cloud_mask.png").string(), spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT16, painted.data()));
        out->close();
    }
    REQUIRE(load_scene((tmp / "scene").string(), back).is_ok());
    CHECK(back.horizon.theta_deg == Approx(std::atan2(20.0, 160.0) * 180 / M_PI));
    CHECK(back.camera.roll_deg == Approx(back.horizon.theta_deg));
    CHECK(back.cloud_mask.at(10, 10, 0) == 1.0f);
    CHECK(back.sun.candidate_x == 12.5);
}

TEST_CASE("scene bundle: flare ghosts round trip exactly, and a bad one is refused", "[analysis][bundle][ghosts]") {
    test::TempDir tmp;
    Scene sc = analyse_synthetic(tmp / "photo.png", tmp / "scene");
    FlareGhost g;
    g.x = 101.25;
    g.y = 77.5;
    g.radius_px = 6.75;
    g.score = 4.5;
    g.profile.assign(FlareGhost::profile_size(), 0.0f);
    for (std::size_t i = 0; i + 3 * FlareGhost::kGhostSectors < g.profile.size(); ++i) g.profile[i] = 0.001f * float(i % 97);
    sc.ghosts = {g};
    io::LoadedImage img;
    REQUIRE(io::read_image((tmp / "photo.png").string(), img).is_ok());
    REQUIRE(save_scene((tmp / "scene").string(), sc, img.rgb).is_ok());
    Scene back;
    REQUIRE(load_scene((tmp / "scene").string(), back).is_ok());
    REQUIRE(back.ghosts.size() == 1);
    CHECK(back.ghosts[0].x == g.x);
    CHECK(back.ghosts[0].radius_px == g.radius_px);
    CHECK(back.ghosts[0].profile == g.profile);
    // Hand edits: a short profile, a negative value, no radius.
    nlohmann::json j;
    { std::ifstream in(tmp / "scene" / "scene.json"); j = nlohmann::json::parse(in); }
    for (int edit = 0; edit < 3; ++edit) {
        nlohmann::json e = j;
        auto& ghost = e["sun"]["ghosts"][0];
        if (edit == 0) ghost["profile"].erase(0);
        if (edit == 1) ghost["profile"][5] = -0.5;
        if (edit == 2) ghost["radius_px"] = 0.0;
        { std::ofstream out(tmp / "scene" / "scene.json"); out << e.dump(2); }
        INFO("edit " << edit);
        const Status st = load_scene((tmp / "scene").string(), back);
        CHECK(st.code() == StatusCode::bad_input);
        CHECK(st.message().find("flare ghost") != std::string::npos);
    }
    // Deleting the ghosts keeps them in the photo: an empty list loads.
    j["sun"]["ghosts"] = nlohmann::json::array();
    { std::ofstream out(tmp / "scene" / "scene.json"); out << j.dump(2); }
    REQUIRE(load_scene((tmp / "scene").string(), back).is_ok());
    CHECK(back.ghosts.empty());
}

TEST_CASE("a relative photo path is stored relative to the bundle: it loads from any working directory", "[analysis][bundle]") {
    test::TempDir tmp;
    fs::create_directories(tmp / "work" / "photos");
    fs::create_directories(tmp / "elsewhere");
    const fs::path before = fs::current_path();
    struct Restore {
        fs::path p;
        ~Restore() { fs::current_path(p); }
    } restore{before};
    // Analysed from tmp/work with the photo given as "photos/p.png", the bundle in out/scene.
    fs::current_path(tmp / "work");
    const ImageF display = test::synthetic_landscape(160, 120, [](double x) { return 50 + 10 * std::sin(x / 20); });
    io::WriteSettings ws;
    ws.dither = false;
    REQUIRE(io::write_image("photos/p.png", test::to_linear(display), nullptr, ws).is_ok());
    io::LoadedImage img;
    REQUIRE(io::read_image("photos/p.png", img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
    REQUIRE(sc.photo_path == "photos/p.png");
    REQUIRE(save_scene("out/scene", sc, img.rgb).is_ok());
    nlohmann::json j;
    { std::ifstream in(tmp / "work" / "out" / "scene" / "scene.json"); j = nlohmann::json::parse(in); }
    CHECK(j["photo"]["path"] == "../../photos/p.png");
    // Loaded (photo hash checked) from another directory.
    fs::current_path(tmp / "elsewhere");
    Scene back;
    const std::string dir = (tmp / "work" / "out" / "scene").string();
    const Status st = load_scene(dir, back);
    INFO(st.message());
    REQUIRE(st.is_ok());
    CHECK(fs::equivalent(resolve_photo_path(dir, back), tmp / "work" / "photos" / "p.png"));
}

TEST_CASE("bad bundles are refused with a clear message", "[analysis][bundle][bad]") {
    test::TempDir tmp;
    analyse_synthetic(tmp / "photo.png", tmp / "scene");
    Scene back;
    SECTION("missing map") {
        fs::remove(tmp / "scene" / "depth.exr");
        const Status s = load_scene((tmp / "scene").string(), back);
        CHECK(s.code() == StatusCode::bad_input);
        CHECK(s.message().find("depth.exr") != std::string::npos);
    }
    SECTION("map of the wrong size") {
        auto out = OIIO::ImageOutput::create("png");
        OIIO::ImageSpec spec(80, 60, 1, OIIO::TypeDesc::UINT8);
        std::vector<std::uint8_t> px(80 * 60, 255);
        REQUIRE(out->open((tmp / "scene" / "sky_mask.png").string(), spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
        out->close();
        const Status s = load_scene((tmp / "scene").string(), back);
        CHECK(s.code() == StatusCode::bad_input);
        CHECK(s.message().find("80x60") != std::string::npos);
    }
    SECTION("the photo changed") {
        const ImageF other(160, 120, 3, 0.3f);
        io::WriteSettings ws;
        REQUIRE(io::write_image((tmp / "photo.png").string(), other, nullptr, ws).is_ok());
        const Status s = load_scene((tmp / "scene").string(), back);
        CHECK(s.code() == StatusCode::bad_input);
        CHECK(s.message().find("changed") != std::string::npos);
    }
    SECTION("not a bundle") {
        const Status s = load_scene((tmp / "nothing").string(), back);
        CHECK(s.code() == StatusCode::bad_input);
    }
    SECTION("corrupt scene.json") {
        { std::ofstream out(tmp / "scene" / "scene.json"); out << "{ \"schema\": "; }
        const Status s = load_scene((tmp / "scene").string(), back);
        CHECK(s.code() == StatusCode::bad_input);
        CHECK(s.message().find("JSON") != std::string::npos);
    }
}
