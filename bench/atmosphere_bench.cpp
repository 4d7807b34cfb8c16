// Atmosphere: cold LUT precompute at the default sizes (4 orders), warm load from the cache,
// and a 1210 x 907 pinhole sky frame (the paper's size) from the LUTs. Items are texels
// (precompute, load) or pixels (sky).
#include <benchmark/benchmark.h>

#include <filesystem>

#include <sunshift/atmosphere/cache.h>
#include <sunshift/atmosphere/render.h>

using namespace sunshift;
using namespace sunshift::atmosphere;

namespace {

// The default LUTs, computed once per benchmark process and cached in the temp folder.
const AtmosphereLuts& default_luts() {
    static const AtmosphereLuts luts = [] {
        AtmosphereLuts l;
        const CacheSettings cache{(std::filesystem::temp_directory_path() / "sunshift-bench-cache").string()};
        (void)get_luts(l, AtmosphereSettings{}, cache, ExecContext());
        return l;
    }();
    return luts;
}

void BM_PrecomputeLuts(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    const AtmosphereSettings settings;
    for (auto _ : state) {
        AtmosphereLuts luts;
        if (!build_luts(luts, settings, ctx).is_ok()) state.SkipWithError("build failed");
        benchmark::DoNotOptimize(luts.scattering.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(default_luts().scattering_texels()));
}
BENCHMARK(BM_PrecomputeLuts)->ArgName("threads")->Arg(2)->Iterations(1)->UseRealTime()
    ->Unit(benchmark::kSecond);

void BM_LoadLutsFromCache(benchmark::State& state) {
    const AtmosphereLuts& ref = default_luts();
    const std::string path =
        (std::filesystem::temp_directory_path() / "sunshift-bench-cache" / "load.exr").string();
    if (!save_luts(path, ref).is_ok()) {
        state.SkipWithError("cannot write the cache file");
        return;
    }
    for (auto _ : state) {
        AtmosphereLuts luts;
        if (!load_luts(path, ref.settings, luts).is_ok()) state.SkipWithError("load failed");
        benchmark::DoNotOptimize(luts.scattering.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(ref.scattering_texels()));
}
BENCHMARK(BM_LoadLutsFromCache)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_SkyPinhole1210x907(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    const Sky sky(default_luts());
    SkyRenderSettings s;
    s.width = 1210;
    s.height = 907;
    s.projection = Projection::pinhole;
    s.camera.pitch_deg = 15.0;
    s.sun_elevation_deg = 20.0;
    s.sun_azimuth_deg = 10.0;
    ImageF out;
    for (auto _ : state) {
        if (!render_sky(out, sky, s, ctx).is_ok()) state.SkipWithError("render failed");
        benchmark::DoNotOptimize(out.data().data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(s.width) * s.height);
}
BENCHMARK(BM_SkyPinhole1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
