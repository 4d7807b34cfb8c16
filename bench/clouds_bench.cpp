// Cloud noise: the textures generated cold (every run from scratch, 128^3 shape, 32^3 detail,
// 128^2 curl) and loaded warm from the cache (the file in the page cache, checksum verified).
#include <benchmark/benchmark.h>

#include <filesystem>

#include <sunshift/clouds/noise.h>

using namespace sunshift;

namespace {

ExecContext context(int threads) {
    ExecSettings es;
    es.threads = threads;
    return ExecContext(es);
}

void BM_CloudNoiseCold(benchmark::State& state) {
    const ExecContext ctx = context(int(state.range(0)));
    for (auto _ : state) {
        clouds::NoiseTextures t;
        if (!clouds::generate_noise(t, clouds::NoiseSettings{}, ctx).is_ok()) state.SkipWithError("generate failed");
        benchmark::DoNotOptimize(t.shape.data());
    }
}
BENCHMARK(BM_CloudNoiseCold)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CloudNoiseWarm(benchmark::State& state) {
    const ExecContext ctx = context(2);
    const std::string dir = (std::filesystem::temp_directory_path() / "sunshift-bench-cache").string();
    clouds::NoiseTextures t;
    (void)clouds::get_noise(t, clouds::NoiseSettings{}, dir, true, true, ctx);
    const std::string path = clouds::noise_cache_path(dir, clouds::NoiseSettings{});
    for (auto _ : state) {
        clouds::NoiseTextures u;
        if (!clouds::load_noise(path, clouds::NoiseSettings{}, u).is_ok()) state.SkipWithError("load failed");
        benchmark::DoNotOptimize(u.shape.data());
    }
}
BENCHMARK(BM_CloudNoiseWarm)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
