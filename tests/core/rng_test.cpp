// Counter-based random numbers: reproducible, uniform, and uncorrelated between keys.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <sunshift/core/rng.h>

using namespace sunshift;

TEST_CASE("the same key gives the same stream, a different field a different one", "[core][rng]") {
    Rng a = rng_for(7, StageId::test, 10, 20, 3, 1);
    Rng b = rng_for(7, StageId::test, 10, 20, 3, 1);
    for (int i = 0; i < 100; ++i) REQUIRE(a.next_u64() == b.next_u64());
    const std::uint64_t base = hash_key(7, StageId::test, 10, 20, 3, 1);
    CHECK(hash_key(8, StageId::test, 10, 20, 3, 1) != base);
    CHECK(hash_key(7, StageId::output_dither, 10, 20, 3, 1) != base);
    CHECK(hash_key(7, StageId::test, 11, 20, 3, 1) != base);
    CHECK(hash_key(7, StageId::test, 10, 21, 3, 1) != base);
    CHECK(hash_key(7, StageId::test, 10, 20, 4, 1) != base);
    CHECK(hash_key(7, StageId::test, 10, 20, 3, 2) != base);
    // x and y are not interchangeable.
    CHECK(hash_key(7, StageId::test, 20, 10, 3, 1) != base);
}

TEST_CASE("first draws over a pixel grid are uniform (chi-square)", "[core][rng]") {
    // 256 x 256 pixels, one draw each, into 64 bins: expected 1024 per bin. With 63 degrees
    // of freedom the 99.9th percentile of chi-square is about 103.4.
    constexpr int kBins = 64;
    std::vector<int> bins(kBins, 0);
    double sum = 0.0;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            const float u = rng_for(1, StageId::test, x, y).uniform();
            REQUIRE(u >= 0.0f);
            REQUIRE(u < 1.0f);
            bins[std::size_t(u * kBins)]++;
            sum += u;
        }
    const double expected = 65536.0 / kBins;
    double chi2 = 0.0;
    for (int n : bins) chi2 += (n - expected) * (n - expected) / expected;
    CHECK(chi2 < 103.4);
    // Mean of U(0,1) is 1/2 with standard error sqrt(1/12/65536) = 0.00113; allow 4 sigma.
    CHECK(std::abs(sum / 65536.0 - 0.5) < 0.0045);
}

TEST_CASE("neighbouring pixels and consecutive samples are uncorrelated", "[core][rng]") {
    // Pearson correlation of n pairs of independent uniforms has standard deviation
    // 1/sqrt(n); with n = 65536 that is 0.0039, so |r| < 0.02 is a 5-sigma bound.
    auto correlation = [](auto pair) {
        double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
        const int n = 65536;
        for (int i = 0; i < n; ++i) {
            const auto [a, b] = pair(i % 256, i / 256);
            sa += a; sb += b; saa += a * a; sbb += b * b; sab += a * b;
        }
        const double cov = sab / n - (sa / n) * (sb / n);
        return cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
    };
    const double r_x = correlation([](int x, int y) {
        return std::pair{double(rng_for(0, StageId::test, x, y).uniform()),
                         double(rng_for(0, StageId::test, x + 1, y).uniform())};
    });
    const double r_sample = correlation([](int x, int y) {
        return std::pair{double(rng_for(0, StageId::test, x, y, 0).uniform()),
                         double(rng_for(0, StageId::test, x, y, 1).uniform())};
    });
    const double r_stream = correlation([](int x, int y) {
        Rng r = rng_for(0, StageId::test, x, y);
        const double a = r.uniform();
        return std::pair{a, double(r.uniform())};
    });
    CHECK(std::abs(r_x) < 0.02);
    CHECK(std::abs(r_sample) < 0.02);
    CHECK(std::abs(r_stream) < 0.02);
}
