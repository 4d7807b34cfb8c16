// The LUT cache: round trip, and every bad file is rejected (never used, never a crash).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <thread>

#include <sunshift/atmosphere/cache.h>

#include "atmosphere/atmosphere_fixture.h"
#include "support/bad_files.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::atmosphere;
namespace fs = std::filesystem;

TEST_CASE("settings JSON round-trips: unknown keys and bad values are refused", "[atmosphere][cache]") {
    AtmosphereSettings s = test::small_atmosphere(3);
    s.mie_density_scale = 2.5;
    AtmosphereSettings back;
    REQUIRE(from_json(to_json(s), back).is_ok());
    CHECK(to_json(back) == to_json(s));
    CHECK(settings_hash(back) == settings_hash(s));
    back.ground_albedo = 0.3;
    CHECK(settings_hash(back) != settings_hash(s));
    CHECK(from_json("{\"bogus\": 1}", back).code() == StatusCode::bad_input);
    CHECK(from_json("{\"ground_albedo\": 7}", back).code() == StatusCode::invalid_argument);
    CHECK(from_json("not json", back).code() == StatusCode::bad_input);
}

TEST_CASE("cache: save/load is exact: corrupt, truncated and stale files are rejected",
          "[atmosphere][cache]") {
    test::TempDir dir;
    const AtmosphereLuts& luts = test::small_luts(2);
    const std::string path = cache_path(dir.path().string(), luts.settings);
    REQUIRE(save_luts(path, luts).is_ok());
    AtmosphereLuts back;
    REQUIRE(load_luts(path, luts.settings, back).is_ok());
    CHECK(back.transmittance == luts.transmittance);
    CHECK(back.scattering == luts.scattering);
    CHECK(back.single_mie == luts.single_mie);
    CHECK(back.irradiance == luts.irradiance);

    // Stale: other settings never read this file (and have another name).
    AtmosphereSettings other = luts.settings;
    other.ground_albedo = 0.2;
    CHECK(cache_path(dir.path().string(), other) != path);
    CHECK(load_luts(path, other, back).code() == StatusCode::bad_input);

    // Truncated.
    const fs::path cut = dir / "cut.exr";
    test::write_truncated(path, cut, 0.7);
    CHECK(load_luts(cut.string(), luts.settings, back).code() == StatusCode::bad_input);

    // One flipped byte in the middle of the pixel data.
    const fs::path bad = dir / "bad.exr";
    fs::copy_file(path, bad);
    {
        std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
        const auto size = fs::file_size(bad);
        f.seekg(std::streamoff(size / 2));
        char c;
        f.read(&c, 1);
        c = char(c ^ 0x5A);
        f.seekp(std::streamoff(size / 2));
        f.write(&c, 1);
    }
    CHECK(load_luts(bad.string(), luts.settings, back).code() == StatusCode::bad_input);
}

TEST_CASE("get_luts recomputes over a corrupt cache file, with a warning", "[atmosphere][cache]") {
    test::TempDir dir;
    const AtmosphereSettings s = test::small_atmosphere(1);
    const std::string path = cache_path(dir.path().string(), s);
    std::ofstream(path) << "garbage";
    int warnings = 0;
    const ExecContext ctx(ExecSettings{2, 64, 0}, [&](LogLevel level, const std::string&) {
        if (level == LogLevel::warning) ++warnings;
    });
    AtmosphereLuts luts;
    CacheOutcome outcome;
    REQUIRE(get_luts(luts, s, CacheSettings{dir.path().string()}, ctx, {}, &outcome).is_ok());
    CHECK(outcome.computed);
    CHECK(outcome.saved);
    CHECK(warnings == 1);
    // Now the cache is valid and is used.
    REQUIRE(get_luts(luts, s, CacheSettings{dir.path().string()}, ctx, {}, &outcome).is_ok());
    CHECK(outcome.loaded);
    CHECK_FALSE(outcome.computed);
}

TEST_CASE("two writers filling the same cache file at once leave a valid file", "[atmosphere][cache]") {
    test::TempDir dir;
    const AtmosphereLuts& luts = test::small_luts(2);
    const std::string path = cache_path(dir.path().string(), luts.settings);
    Status a, b;
    std::thread t1([&] { for (int i = 0; i < 3; ++i) a = save_luts(path, luts); });
    std::thread t2([&] { for (int i = 0; i < 3; ++i) b = save_luts(path, luts); });
    // A reader racing the writers sees either no file or a complete one.
    for (int i = 0; i < 20; ++i) {
        AtmosphereLuts seen;
        const Status s = load_luts(path, luts.settings, seen);
        if (s.is_ok()) CHECK(seen.scattering == luts.scattering);
    }
    t1.join();
    t2.join();
    CHECK(a.is_ok());
    CHECK(b.is_ok());
    AtmosphereLuts back;
    REQUIRE(load_luts(path, luts.settings, back).is_ok());
    int temps = 0;
    for (const auto& e : fs::directory_iterator(dir.path()))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) ++temps;
    CHECK(temps == 0);
}
