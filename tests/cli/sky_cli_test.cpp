// `sunshift sky` and `sunshift precompute` as a user runs them (small LUTs via --atmosphere).
#include <catch2/catch.hpp>

#include <fstream>
#include <thread>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <sunshift/atmosphere/settings.h>

#include "atmosphere/atmosphere_fixture.h"
#include "support/test_env.h"

using namespace sunshift::test;

TEST_CASE("sky: equirect HDRI with the sun on the centre column, absolute units recorded",
          "[cli][atmosphere]") {
    TempDir dir;
    const auto settings_file = dir / "atm.json";
    std::ofstream(settings_file) << sunshift::atmosphere::to_json(small_atmosphere(2));
    const std::string common = " --atmosphere " + quote(settings_file.string()) + " --cache-dir " +
                               quote((dir / "cache").string());
    RunResult r = run_cli("precompute -q" + common);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("atmosphere-") != std::string::npos);
    CHECK(r.out.find("cloud-noise-") != std::string::npos);
    r = run_cli("precompute" + common);
    CHECK(r.out.find("up to date") != std::string::npos);
    CHECK(r.out.find("up to date: " + (dir / "cache").string() + "/cloud-noise-") != std::string::npos);

    const std::string out = (dir / "sky.exr").string();
    // 512 x 256 pixels of 0.7 deg; the disc enlarged 4x (radius 1.07 deg) covers pixel centres.
    r = run_cli("sky -q --sun-elevation 20 --sun-azimuth 0 --width 512 --height 256 --sun-size 4 -o " +
                quote(out) + common);
    REQUIRE(r.exit_code == 0);
    auto in = OIIO::ImageInput::open(out);
    REQUIRE(in);
    CHECK(in->spec().format == OIIO::TypeDesc::FLOAT);
    CHECK(in->spec().get_string_attribute("sunshift:units").find("cd/m^2") != std::string::npos);
    CHECK(in->spec().get_string_attribute("sunshift:sun_elevation_deg") == "20.000000");
    std::vector<float> px(512 * 256 * 3);
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    int best = 0;
    for (int i = 1; i < 512 * 256; ++i)
        if (px[std::size_t(i) * 3 + 1] > px[std::size_t(best) * 3 + 1]) best = i;
    // Azimuth 0 at the centre column (x = 256), elevation 20 deg at row (90 - 20) / 180 * 256
    // = 99.6; the disc is about 3 pixels across.
    CHECK(std::abs(best % 512 + 0.5 - 256.0) <= 2.0);
    CHECK(std::abs(best / 512 + 0.5 - 99.6) <= 2.0);

    r = run_cli("sky --sun-elevation 200 -o " + quote(out) + common);
    CHECK(r.exit_code == 1);
    r = run_cli("sky --projection cube -o " + quote(out) + common);
    CHECK(r.exit_code == 1);
}

TEST_CASE("precompute: three processes on one empty cache folder fill each file once", "[cli][cache]") {
    TempDir dir;
    const auto settings_file = dir / "atm.json";
    std::ofstream(settings_file) << sunshift::atmosphere::to_json(small_atmosphere(2));
    const std::string args = "precompute --verbose --atmosphere " + quote(settings_file.string()) + " --cache-dir " +
                             quote((dir / "cache").string());
    std::vector<RunResult> runs(3);
    std::vector<std::thread> procs;
    for (auto& r : runs) procs.emplace_back([&r, &args] { r = run_cli(args); });
    for (auto& p : procs) p.join();
    int wrote_atmosphere = 0, wrote_noise = 0;
    for (const RunResult& r : runs) {
        REQUIRE(r.exit_code == 0);
        wrote_atmosphere += r.out.find("wrote " + (dir / "cache").string() + "/atmosphere-") != std::string::npos;
        wrote_noise += r.out.find("wrote " + (dir / "cache").string() + "/cloud-noise-") != std::string::npos;
        CHECK(r.err.find("warning") == std::string::npos);
    }
    CHECK(wrote_atmosphere == 1);
    CHECK(wrote_noise == 1);
}
