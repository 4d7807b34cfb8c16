// The tiled executor's own cost: an empty kernel over a 1210 x 907 frame (the paper's size)
// and a light per-pixel kernel, by thread count and tile size. Items are pixels.
#include <benchmark/benchmark.h>

#include <sunshift/core/parallel.h>
#include <sunshift/core/rng.h>
#include <sunshift/post/exposure.h>

using namespace sunshift;

namespace {
constexpr int kW = 1210, kH = 907;

void BM_ExecutorEmptyKernel(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), int(state.range(1)), 0});
    const Roi domain = roi_of_size(kW, kH);
    for (auto _ : state) {
        parallel_tiles(domain, ctx, [](const Tile& t) { benchmark::DoNotOptimize(t.index); });
    }
    state.SetItemsProcessed(state.iterations() * domain.npixels());
}
BENCHMARK(BM_ExecutorEmptyKernel)
    ->ArgNames({"threads", "tile"})
    ->Args({1, 64})->Args({2, 64})->Args({2, 16})->Args({2, 256})
    ->UseRealTime()->Unit(benchmark::kMicrosecond);

// A kernel that draws one random number per pixel and writes it: the floor of any stage.
void BM_ExecutorNoiseKernel(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    ImageF img(kW, kH, 1);
    for (auto _ : state) {
        parallel_tiles(img.roi(), ctx, [&](const Tile& t) {
            for (int y = t.roi.y0; y < t.roi.y1; ++y)
                for (int x = t.roi.x0; x < t.roi.x1; ++x)
                    img.at(x, y, 0) = rng_for(0, StageId::test, x, y).uniform();
        });
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * img.roi().npixels());
}
BENCHMARK(BM_ExecutorNoiseKernel)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The deterministic reduction behind every mean: log-average luminance of an RGB frame.
void BM_LogAverageLuminance(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    ImageF img(kW, kH, 3, 0.2f);
    for (auto _ : state) benchmark::DoNotOptimize(post::log_average_luminance(img, ctx));
    state.SetItemsProcessed(state.iterations() * img.roi().npixels());
}
BENCHMARK(BM_LogAverageLuminance)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);
}  // namespace
