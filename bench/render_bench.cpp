// The relit frame at the paper's size (1210 x 907) from a loaded scene: the example photo
// resized, analysed once; each iteration renders the skies, transfers, recolours, blends and
// tone maps for a new sun (clear-sky path): a single frame (plan included, as `sunshift
// render` does) and a frame of a sequence (plan reused). Stage means are counters (ms). Also the mean sky
// colour alone (the paper's GPU spent 123 ms of its 137 ms frame on it).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include <sunshift/analysis/analyze.h>
#include <sunshift/atmosphere/cache.h>
#include <sunshift/io/image_io.h>
#include <sunshift/render/relight.h>

using namespace sunshift;

namespace {

struct Setup {
    ImageF photo;
    analysis::Scene scene;
    atmosphere::AtmosphereLuts luts;
};

const Setup& setup() {
    static const Setup s = [] {
        Setup q;
        io::LoadedImage img;
        (void)io::read_image(SUNSHIFT_BENCH_PHOTO, img);
        // Box-resize 2400 x 1600 to 1210 x 907 (nearest-area; content is all that matters).
        q.photo = ImageF(1210, 907, 3);
        for (int y = 0; y < 907; ++y)
            for (int x = 0; x < 1210; ++x)
                for (int c = 0; c < 3; ++c)
                    q.photo.at(x, y, c) = img.rgb.at(x * 2400 / 1210, y * 1600 / 907, c);
        io::ImageInfo info = img.info;
        info.path.clear();
        (void)analysis::analyze(q.photo, info, analysis::AnalysisSettings{}, ExecContext(), q.scene);
        const atmosphere::CacheSettings cache{(std::filesystem::temp_directory_path() / "sunshift-bench-cache").string()};
        (void)atmosphere::get_luts(q.luts, atmosphere::AtmosphereSettings{}, cache, ExecContext());
        return q;
    }();
    return s;
}

// Runs `frame(rs, f, timings)` once an iteration with the sun at 12 deg elevation going down
// by 0.1 deg a frame (azimuth -15); reports the per-stage means (ms) as counters.
template <class RenderFn>
void run_frames(benchmark::State& state, RenderFn&& frame) {
    render::RelightSettings rs;
    rs.sun.placement = render::SunPlacement::angles;
    rs.sun.azimuth_deg = -15.0;
    std::map<std::string, double> stage_ms;
    int k = 0;
    for (auto _ : state) {
        rs.sun.elevation_deg = 12.0 - 0.1 * (k++ % 50);
        StageTimings t;
        if (!frame(rs, t)) {
            state.SkipWithError("relight failed");
            return;
        }
        for (const auto& [name, ms] : t.entries()) stage_ms[name] += ms;
    }
    for (const auto& [name, ms] : stage_ms)
        state.counters[name] = benchmark::Counter(ms / double(state.iterations()));
    state.SetItemsProcessed(state.iterations() * 1210 * 907);
}

// One frame as `sunshift render` makes it: plan included, a fresh Frame.
void BM_RelightFrame1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    const atmosphere::Sky sky(s.luts);
    run_frames(state, [&](const render::RelightSettings& rs, StageTimings& t) {
        render::Frame f;
        const bool ok = render::relight(s.photo, s.scene, sky, rs, ctx, f, &t).is_ok();
        benchmark::DoNotOptimize(f.image.data().data());
        return ok;
    });
}
BENCHMARK(BM_RelightFrame1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Frames of a sequence or an editing session: the plan made once, every frame into the same
// Frame (its buffers reused).
void BM_RelightSequenceFrame1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    const atmosphere::Sky sky(s.luts);
    render::RelightSettings plan_settings;
    plan_settings.sun.placement = render::SunPlacement::angles;
    render::RelightPlan plan;
    if (!render::make_plan(s.photo, s.scene, sky, plan_settings, ctx, plan).is_ok()) {
        state.SkipWithError("plan failed");
        return;
    }
    render::Frame f;
    run_frames(state, [&](const render::RelightSettings& rs, StageTimings& t) {
        const bool ok = render::relight(plan, rs, ctx, f, &t).is_ok();
        benchmark::DoNotOptimize(f.image.data().data());
        return ok;
    });
}
BENCHMARK(BM_RelightSequenceFrame1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_MeanSkyColour1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    for (auto _ : state) {
        const auto m = render::weighted_mean_rgb(s.photo, s.scene.sky_alpha, ctx);
        benchmark::DoNotOptimize(m);
    }
    state.SetItemsProcessed(state.iterations() * 1210 * 907);
}
BENCHMARK(BM_MeanSkyColour1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
