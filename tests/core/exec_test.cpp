// The tiled executor: tiles cover the domain exactly once, parallel_tiles calls every tile
// once whatever the thread count, and deterministic_reduce is bit-identical across thread
// counts and tile sizes.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <sunshift/core/parallel.h>
#include <sunshift/core/rng.h>

using namespace sunshift;

TEST_CASE("a TileGrid covers every pixel of the domain exactly once", "[core][exec]") {
    for (int tile : {8, 16, 37, 64, 1000}) {
        const Roi domain{3, 5, 3 + 301, 5 + 123};
        const TileGrid grid(domain, tile);
        std::vector<int> hits(std::size_t(domain.npixels()), 0);
        for (int i = 0; i < grid.size(); ++i) {
            const Tile t = grid.tile(i);
            REQUIRE(t.index == i);
            REQUIRE(!t.roi.empty());
            REQUIRE(t.roi.width() <= tile);
            REQUIRE(t.roi.height() <= tile);
            for (int y = t.roi.y0; y < t.roi.y1; ++y)
                for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                    REQUIRE(domain.contains(x, y));
                    hits[std::size_t((y - domain.y0) * domain.width() + (x - domain.x0))]++;
                }
        }
        for (int h : hits) REQUIRE(h == 1);
        REQUIRE(grid.cols() == (301 + tile - 1) / tile);
    }
    REQUIRE(TileGrid(Roi{}, 64).size() == 0);
}

TEST_CASE("parallel_tiles calls the kernel once per tile for 1, 2 and 3 threads", "[core][exec]") {
    for (int threads : {1, 2, 3}) {
        const ExecContext ctx(ExecSettings{threads, 16, 0});
        REQUIRE(ctx.threads() == threads);
        const TileGrid grid(roi_of_size(200, 90), ctx.tile_size());
        std::vector<std::atomic<int>> calls(std::size_t(grid.size()));
        parallel_tiles(grid, ctx, [&](const Tile& t) { calls[std::size_t(t.index)]++; });
        for (auto& c : calls) REQUIRE(c.load() == 1);
    }
}

TEST_CASE("an exception in a kernel reaches the caller", "[core][exec]") {
    const ExecContext ctx(ExecSettings{2, 16, 0});
    REQUIRE_THROWS_AS(parallel_tiles(roi_of_size(64, 64), ctx,
                                     [](const Tile& t) {
                                         if (t.index == 5) throw std::runtime_error("boom");
                                     }),
                      std::runtime_error);
}

TEST_CASE("validate(ExecSettings) rejects out-of-range values", "[core][exec]") {
    CHECK(validate(ExecSettings{}).is_ok());
    CHECK(validate(ExecSettings{-1, 64, 0}).code() == StatusCode::invalid_argument);
    CHECK(validate(ExecSettings{2, 4, 0}).code() == StatusCode::invalid_argument);
    CHECK(validate(ExecSettings{2, 5000, 0}).code() == StatusCode::invalid_argument);
    CHECK(hardware_threads() >= 1);
}

TEST_CASE("deterministic_reduce is bit-identical for threads 1/2/3 and tiles 16/64/37",
          "[core][exec][determinism]") {
    // Values spanning many magnitudes make float addition order visible: a sum in another
    // order would differ in its last bits.
    const Roi domain = roi_of_size(517, 333);
    auto value = [](int x, int y) {
        Rng r = rng_for(3, StageId::test, x, y);
        return std::exp(20.0 * r.uniform_double() - 10.0);
    };
    auto reduce = [&](int threads, int tile) {
        const ExecContext ctx(ExecSettings{threads, tile, 0});
        return deterministic_reduce(
            domain, ctx, 0.0,
            [&](const Roi& r) {
                double s = 0.0;
                for (int y = r.y0; y < r.y1; ++y)
                    for (int x = r.x0; x < r.x1; ++x) s += value(x, y);
                return s;
            },
            [](double a, double b) { return a + b; });
    };
    const double ref = reduce(1, 64);
    for (int threads : {1, 2, 3})
        for (int tile : {16, 64, 37}) {
            INFO("threads " << threads << ", tile " << tile);
            REQUIRE(reduce(threads, tile) == ref);
        }
    // And it is the sum (to rounding): compare with a plain serial sum in long double.
    long double serial = 0.0L;
    for (int y = 0; y < domain.height(); ++y)
        for (int x = 0; x < domain.width(); ++x) serial += value(x, y);
    CHECK(ref == Approx(double(serial)).epsilon(1e-12));
}

TEST_CASE("a cancel token stops parallel_tiles: none run when cancelled first, the rest skipped mid-way", "[core][exec][cancel]") {
    for (int threads : {1, 2}) {
        const ExecContext ctx(ExecSettings{threads, 8, 0});
        const TileGrid grid(roi_of_size(512, 512), ctx.tile_size());  // 4096 tiles
        const CancelToken token;
        const ExecContext c = ctx.with_cancel(token);
        CHECK(!c.cancelled());
        CHECK(!ctx.cancelled());
        std::atomic<int> calls{0};
        // Cancelled by the kernel itself after 100 tiles (as a drag would, from any thread).
        parallel_tiles(grid, c, [&](const Tile&) {
            if (++calls == 100) token.cancel();
        });
        CHECK(c.cancelled());
        CHECK(!ctx.cancelled());  // the context without the token is untouched
        CHECK(calls.load() >= 100);
        CHECK(calls.load() < grid.size() / 2);
        calls = 0;
        parallel_tiles(grid, c, [&](const Tile&) { ++calls; });
        CHECK(calls.load() == 0);
        parallel_tiles(grid, ctx, [&](const Tile&) { ++calls; });
        CHECK(calls.load() == grid.size());
    }
}
