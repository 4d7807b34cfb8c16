// The CLI as a user meets it: exit codes, one-line errors naming the file, no partial
// outputs, --help and --version, info and convert on real photos.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/bad_files.h"
#include "support/test_env.h"

using namespace sunshift::test;
namespace fs = std::filesystem;

namespace {
int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

// The bad-input contract: exit 2, exactly one line on stderr naming `file`, no stdout.
void expect_bad_input(const RunResult& r, const std::string& file) {
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.rfind("sunshift: error: ", 0) == 0);
    CHECK(r.err.find(file) != std::string::npos);
    CHECK(r.out.empty());
}
}  // namespace

TEST_CASE("version and help of every command exit 0", "[cli]") {
    RunResult r = run_cli("--version");
    CHECK(r.exit_code == 0);
    CHECK(r.out.find("sunshift 0.") != std::string::npos);
    for (const char* cmd : {"", "info ", "convert "}) {
        INFO(cmd);
        r = run_cli(std::string(cmd) + "--help");
        CHECK(r.exit_code == 0);
        CHECK(r.out.find("Usage") != std::string::npos);
    }
    CHECK(run_cli("convert --help").out.find("--threads") != std::string::npos);
}

TEST_CASE("usage errors exit 1 with one line", "[cli]") {
    for (const char* args : {"", "frobnicate", "info", "info a b", "convert x.jpg",
                             "info --threads -3 x.jpg", "convert in.jpg -o o.png --bits 12"}) {
        INFO(args);
        const RunResult r = run_cli(args);
        CHECK(r.exit_code == 1);
        CHECK(lines(r.err) == 1);
    }
}

TEST_CASE("sunshift info reports the example photo, as text and JSON", "[cli]") {
    const std::string photo = example_photo().string();
    RunResult r = run_cli("info " + quote(photo));
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("2400 x 1600") != std::string::npos);
    CHECK(r.out.find("sRGB") != std::string::npos);
    r = run_cli("info --json " + quote(photo));
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["width"] == 2400);
    CHECK(j["height"] == 1600);
    CHECK(j["channels"] == 3);
    CHECK(j["pixel_type"] == "uint8");
    CHECK(j["orientation"] == 1);
    CHECK(j["stats"]["mean_luminance_linear"].get<double>() > 0.01);
    // The sun in this photo is clipped: a few pixels are saturated.
    CHECK(j["stats"]["clipped_fraction"].get<double>() > 0.0);
    r = run_cli("info --header-only --json " + quote(photo));
    REQUIRE(r.exit_code == 0);
    CHECK_FALSE(nlohmann::json::parse(r.out).contains("stats"));
}

TEST_CASE("sunshift info on every shared photo succeeds and agrees with the header",
          "[cli][photos][collection]") {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(collection_dir())) {
        const std::string ext = e.path().extension().string();
        if (ext != ".jpg" && ext != ".png" && ext != ".exr" && ext != ".hdr") continue;
        INFO(e.path().string());
        const RunResult r = run_cli("info --json " + quote(e.path().string()));
        REQUIRE(r.exit_code == 0);
        const auto j = nlohmann::json::parse(r.out);
        CHECK(j["width"].get<int>() >= 480);
        CHECK(j["height"].get<int>() >= 480);
        CHECK(j["stats"]["mean_luminance_linear"].get<double>() > 0.0);
        ++n;
    }
    CHECK(n >= 38);
}

TEST_CASE("bad input: exit 2, one line naming the file, no output file", "[cli][bad]") {
    TempDir dir;
    const std::string out = (dir / "out.png").string();
    auto convert = [&](const fs::path& in) {
        return run_cli("convert " + quote(in.string()) + " -o " + quote(out));
    };
    expect_bad_input(convert(dir / "missing.jpg"), "missing.jpg");
    std::ofstream(dir / "text.png") << "hello";
    expect_bad_input(convert(dir / "text.png"), "text.png");
    write_truncated(example_photo(), dir / "cut.jpg", 0.6);
    expect_bad_input(convert(dir / "cut.jpg"), "cut.jpg");
    write_truncated(photo("cumulus_sea_palm_island_01.png"), dir / "cut.png", 0.6);
    expect_bad_input(convert(dir / "cut.png"), "cut.png");
    write_test_exr(dir / "whole.exr");
    write_truncated(dir / "whole.exr", dir / "cut.exr", 0.6);
    expect_bad_input(convert(dir / "cut.exr"), "cut.exr");
    write_ppm(dir / "zero.ppm", 0, 0);
    expect_bad_input(convert(dir / "zero.ppm"), "zero.ppm");
    write_ppm(dir / "one.ppm", 1, 1);
    expect_bad_input(convert(dir / "one.ppm"), "one.ppm");
    write_png_header_only(dir / "bomb.png", 100000, 100000);
    expect_bad_input(convert(dir / "bomb.png"), "bomb.png");
    expect_bad_input(run_cli("info " + quote((dir / "bomb.png").string())), "bomb.png");
    expect_bad_input(run_cli("info " + quote((dir / "cut.jpg").string())), "cut.jpg");
    CHECK_FALSE(fs::exists(out));

    // Output problems, found before the input is decoded.
    const std::string good = example_photo().string();
    const std::string nofolder = (dir / "no" / "such" / "x.png").string();
    expect_bad_input(run_cli("convert " + quote(good) + " -o " + quote(nofolder)), nofolder);
    std::ofstream(dir / "file").close();
    const std::string under_file = (dir / "file" / "x.png").string();
    expect_bad_input(run_cli("convert " + quote(good) + " -o " + quote(under_file)), under_file);
    expect_bad_input(run_cli("convert " + quote(good) + " -o /proc/sunshift-test.png"),
                     "/proc/sunshift-test.png");
    const std::string badext = (dir / "x.webpx").string();
    expect_bad_input(run_cli("convert " + quote(good) + " -o " + quote(badext)), badext);
    for (const auto& e : fs::directory_iterator(dir.path())) {
        INFO(e.path().string());
        CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
    }
}

TEST_CASE("convert writes each format and --timings prints a table", "[cli]") {
    TempDir dir;
    const std::string in = photo("tilted_horizon_uav_haze_01.jpg").string();
    for (const char* name : {"o.exr", "o.png", "o.jpg", "o.tif"}) {
        INFO(name);
        const RunResult r = run_cli("convert " + quote(in) + " -o " + quote((dir / name).string()) +
                                    " --exposure -1 --timings");
        CHECK(r.exit_code == 0);
        CHECK(r.out.find("Total") != std::string::npos);
        CHECK(fs::file_size(dir / name) > 1000);
    }
    const RunResult q = run_cli("convert -q " + quote(in) + " -o " + quote((dir / "q.png").string()));
    CHECK(q.exit_code == 0);
    CHECK(q.out.empty());
}
