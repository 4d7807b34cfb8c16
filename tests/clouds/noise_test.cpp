// Cloud noise (src/clouds/noise.cpp, noise_cache.cpp): exact Worley F1, tileability, octave
// frequencies, value statistics, determinism and the cache's rules.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include <sunshift/clouds/noise.h>
#include <sunshift/io/file_lock.h>

#include "clouds/noise_kernels.h"
#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::clouds;

namespace {

// One shared generation (default settings) for the statistics tests.
const NoiseTextures& textures() {
    static const NoiseTextures t = [] {
        NoiseTextures q;
        REQUIRE(generate_noise(q, NoiseSettings{}, ExecContext()).is_ok());
        return q;
    }();
    return t;
}

float texel(const NoiseTextures& t, int x, int y, int z, int c) {
    const int n = t.settings.shape_size;
    return t.shape[((std::size_t(z) * n + std::size_t(y)) * n + std::size_t(x)) * 4 + std::size_t(c)] / 255.0f;
}

}  // namespace

TEST_CASE("Worley rows equal the plain 5x5x5 search at every texel (no square cells)", "[clouds][noise]") {
    // The row kernel searches 3 x 3 x 3 cells four texels at a time and falls back to 5 x 5 x 5
    // where the nearest point found is over one cell away; the reference always searches
    // 5 x 5 x 5. Any texel where a 3 x 3 x 3-only search is wrong shows as a difference (the
    // kernels round their sums in another order: equal to 1e-5).
    for (int cells : {4, 8, 16, 32}) {
        INFO("cells " << cells);
        const clouds::detail::Worley3 w(32, cells, 7, 3);
        std::vector<float> row(32);
        int fallbacks_needed = 0;
        for (int z = 0; z < 32; ++z)
            for (int y = 0; y < 32; ++y) {
                w.row(y, z, row.data());
                for (int x = 0; x < 32; ++x) {
                    REQUIRE(row[std::size_t(x)] == Approx(w.reference(x, y, z)).margin(1e-5));
                    fallbacks_needed += row[std::size_t(x)] == 0.0f;
                }
            }
        CHECK(fallbacks_needed < 32 * 32 * 32 / 20);
    }
}

TEST_CASE("Worley octave: one peak per cell (the frequency is the cell count)", "[clouds][noise]") {
    // Inverted F1 peaks at each feature point: the number of strict local maxima over the 26
    // neighbours (with wrap) is about cells^3 (a point between texels still makes one peak;
    // two points closer than a texel can merge).
    for (int cells : {4, 8}) {
        const int n = 64;
        const clouds::detail::Worley3 w(n, cells, 11, 0);
        std::vector<float> v(std::size_t(n) * n * n);
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y) w.row(y, z, &v[(std::size_t(z) * n + std::size_t(y)) * n]);
        auto at = [&](int x, int y, int z) {
            return v[(std::size_t((z + n) % n) * n + std::size_t((y + n) % n)) * n + std::size_t((x + n) % n)];
        };
        int peaks = 0;
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const float c = at(x, y, z);
                    bool peak = true;
                    for (int dz = -1; dz <= 1 && peak; ++dz)
                        for (int dy = -1; dy <= 1 && peak; ++dy)
                            for (int dx = -1; dx <= 1 && peak; ++dx)
                                if ((dx || dy || dz) && at(x + dx, y + dy, z + dz) >= c) peak = false;
                    peaks += peak;
                }
        INFO("cells " << cells << ": " << peaks << " peaks");
        CHECK(peaks >= int(0.8 * cells * cells * cells));
        CHECK(peaks <= cells * cells * cells);
    }
}

TEST_CASE("cloud noise tiles: across its borders it changes as between neighbours", "[clouds][noise]") {
    const NoiseTextures& t = textures();
    const int n = t.settings.shape_size;
    for (int c = 0; c < 4; ++c) {
        double inside = 0, across = 0, count = 0;
        for (int z = 0; z < n; z += 7)
            for (int y = 0; y < n; y += 3) {
                inside += std::fabs(texel(t, n / 2, y, z, c) - texel(t, n / 2 - 1, y, z, c));
                across += std::fabs(texel(t, 0, y, z, c) - texel(t, n - 1, y, z, c));
                // and along y and z
                inside += std::fabs(texel(t, y, n / 2, z, c) - texel(t, y, n / 2 - 1, z, c));
                across += std::fabs(texel(t, y, 0, z, c) - texel(t, y, n - 1, z, c));
                inside += std::fabs(texel(t, y, z, n / 2, c) - texel(t, y, z, n / 2 - 1, c));
                across += std::fabs(texel(t, y, z, 0, c) - texel(t, y, z, n - 1, c));
                count += 3;
            }
        INFO("channel " << c << ": mean step inside " << inside / count << ", across the border " << across / count);
        CHECK(across / count < 1.3 * inside / count);
        CHECK(across / count > 0.7 * inside / count);
    }
    // The curl texture too (2D).
    const int k = t.settings.curl_size;
    double inside = 0, across = 0;
    for (int y = 0; y < k; ++y)
        for (int c = 0; c < 3; ++c) {
            inside += std::fabs(int(t.curl[(std::size_t(y) * k + k / 2) * 3 + c]) - int(t.curl[(std::size_t(y) * k + k / 2 - 1) * 3 + c]));
            across += std::fabs(int(t.curl[(std::size_t(y) * k) * 3 + c]) - int(t.curl[(std::size_t(y) * k + k - 1) * 3 + c]));
        }
    CHECK(across < 1.3 * inside);
}

TEST_CASE("cloud noise statistics: each channel spans its range around the middle", "[clouds][noise]") {
    // R (Perlin-Worley, floor W) sits high: mean about 0.74; the Worley FBMs about 0.48.
    const NoiseTextures& t = textures();
    for (int c = 0; c < 4; ++c) {
        double sum = 0;
        int lo = 255, hi = 0;
        for (std::size_t i = std::size_t(c); i < t.shape.size(); i += 4) {
            sum += t.shape[i];
            lo = std::min<int>(lo, t.shape[i]);
            hi = std::max<int>(hi, t.shape[i]);
        }
        const double mean = sum / double(t.shape.size() / 4) / 255.0;
        INFO("shape channel " << c << ": mean " << mean << ", range " << lo << ".." << hi);
        if (c == 0) {
            CHECK(mean > 0.6);
            CHECK(mean < 0.85);
        } else {
            CHECK(mean > 0.35);
            CHECK(mean < 0.6);
        }
        CHECK(lo < 60);
        CHECK(hi > 220);
    }
    // The curl vectors are centred (a divergence-free field has no mean drift).
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < t.curl.size(); i += 3) {
        mx += t.curl[i] / 255.0 - 0.5;
        my += t.curl[i + 1] / 255.0 - 0.5;
    }
    CHECK(std::fabs(mx / double(t.curl.size() / 3)) < 0.02);
    CHECK(std::fabs(my / double(t.curl.size() / 3)) < 0.02);
}

TEST_CASE("cloud noise is a function of its seed: any thread count, a new seed a new texture", "[clouds][noise][determinism]") {
    NoiseSettings s;
    s.shape_size = 32;
    s.detail_size = 16;
    s.curl_size = 32;
    NoiseTextures a, b, c;
    REQUIRE(generate_noise(a, s, ExecContext(ExecSettings{1, 64, 0})).is_ok());
    REQUIRE(generate_noise(b, s, ExecContext(ExecSettings{2, 64, 0})).is_ok());
    CHECK(a.shape == b.shape);
    CHECK(a.detail == b.detail);
    CHECK(a.curl == b.curl);
    s.seed = 2;
    REQUIRE(generate_noise(c, s, ExecContext()).is_ok());
    CHECK(c.shape != a.shape);
    CHECK(noise_key(s) != noise_key(a.settings));
}

TEST_CASE("cloud noise settings out of range are refused", "[clouds][noise][bad-input]") {
    NoiseTextures t;
    NoiseSettings s;
    s.shape_size = 100;  // not a power of two
    CHECK(generate_noise(t, s, ExecContext()).code() == StatusCode::invalid_argument);
    s = NoiseSettings{};
    s.detail_size = 8;
    CHECK(generate_noise(t, s, ExecContext()).code() == StatusCode::invalid_argument);
}

TEST_CASE("cloud noise cache: round trip, and stale, truncated or corrupt files are not used", "[clouds][noise][cache]") {
    test::TempDir dir;
    NoiseSettings s;
    s.shape_size = 32;
    s.detail_size = 16;
    s.curl_size = 32;
    NoiseTextures made, loaded;
    NoiseCacheOutcome o;
    REQUIRE(get_noise(made, s, dir.path().string(), true, true, ExecContext(), &o).is_ok());
    CHECK(o.generated);
    CHECK(o.saved);
    REQUIRE(std::filesystem::exists(o.path));
    REQUIRE(get_noise(loaded, s, dir.path().string(), true, true, ExecContext(), &o).is_ok());
    CHECK(o.loaded);
    CHECK(loaded.shape == made.shape);
    CHECK(loaded.curl == made.curl);
    // Another seed is another file: this one is refused for it.
    NoiseSettings other = s;
    other.seed = 9;
    NoiseTextures x;
    CHECK(load_noise(o.path, other, x).code() == StatusCode::bad_input);
    // One flipped byte in the payload.
    {
        std::fstream f(o.path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(64 + 1000);
        char byte = 0;
        f.read(&byte, 1);
        f.seekp(64 + 1000);
        byte = char(byte ^ 0x10);
        f.write(&byte, 1);
    }
    const Status corrupt = load_noise(o.path, s, x);
    CHECK(corrupt.code() == StatusCode::bad_input);
    CHECK_THAT(corrupt.message(), Catch::Contains("checksum"));
    // get_noise regenerates (and rewrites) instead of using it.
    REQUIRE(get_noise(loaded, s, dir.path().string(), true, true, ExecContext(), &o).is_ok());
    CHECK(o.generated);
    CHECK(loaded.shape == made.shape);
    // Truncated.
    std::filesystem::resize_file(o.path, 64 + 100);
    CHECK(load_noise(o.path, s, x).code() == StatusCode::bad_input);
    // No temporary files left beside it: the entry and its lock file (io/file_lock.h).
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
    CHECK(files == 2);
    CHECK(std::filesystem::exists(io::FileLock::lock_path_for(o.path)));
}
