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
#include <sunshift/clouds/noise.h>
#include <sunshift/io/image_io.h>
#include <sunshift/edit/renderer.h>
#include <sunshift/render/relight.h>
#include <sunshift/sequence/frame_writer.h>

using namespace sunshift;

namespace {

struct Photo {
    ImageF photo;
    analysis::Scene scene;
};

struct Setup {
    Photo clear, cloudy;
    atmosphere::AtmosphereLuts luts;
    render::CloudResources clouds;
};

// A photo resized to w x h (nearest; content is all that matters) and analysed.
Photo load(const char* path, int w, int h) {
    Photo q;
    io::LoadedImage img;
    (void)io::read_image(path, img);
    q.photo = ImageF(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                q.photo.at(x, y, c) = img.rgb.at(x * img.rgb.width() / w, y * img.rgb.height() / h, c);
    io::ImageInfo info = img.info;
    info.path.clear();
    (void)analysis::analyze(q.photo, info, analysis::AnalysisSettings{}, ExecContext(), q.scene);
    return q;
}

const Setup& setup() {
    static const Setup s = [] {
        Setup q;
        q.clear = load(SUNSHIFT_BENCH_PHOTO, 1210, 907);
        q.cloudy = load(SUNSHIFT_BENCH_CLOUDY_PHOTO, 1210, 907);
        const std::string dir = (std::filesystem::temp_directory_path() / "sunshift-bench-cache").string();
        (void)atmosphere::get_luts(q.luts, atmosphere::AtmosphereSettings{}, atmosphere::CacheSettings{dir}, ExecContext());
        clouds::NoiseTextures t;
        (void)clouds::get_noise(t, clouds::NoiseSettings{}, dir, true, true, ExecContext());
        q.clouds.noise = std::make_shared<const clouds::CloudNoise>(t, ExecContext());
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
        const bool ok = render::relight(s.clear.photo, s.clear.scene, sky, rs, ctx, f, &t, &s.clouds).is_ok();
        benchmark::DoNotOptimize(f.image.data().data());
        return ok;
    });
}
BENCHMARK(BM_RelightFrame1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// A cloudy frame (cumulus over a sea: clouds over about half the sky), the photo's clouds
// kept and relit by the volume at full quality, plan included.
void BM_CloudyFrame1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    const atmosphere::Sky sky(s.luts);
    run_frames(state, [&](const render::RelightSettings& rs, StageTimings& t) {
        render::Frame f;
        const bool ok = render::relight(s.cloudy.photo, s.cloudy.scene, sky, rs, ctx, f, &t, &s.clouds).is_ok();
        benchmark::DoNotOptimize(f.image.data().data());
        return ok;
    });
}
BENCHMARK(BM_CloudyFrame1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// The lighting effects (issue 17) on the cloudy photo, clouds kept: shadows (terrain shadow
// map + cloud shadows), light shafts and the lens flare, a frame as `sunshift render --effects
// all` makes it (plan included: the original sun's shadows and shafts are the plan's) and a
// frame with the plan reused (arg 1: what a sequence or a sun drag pays). The counters are
// every stage's mean (ms): "Shadows: shadow map", "Shadows: lookups", "Light shafts: ...",
// "Lens flare", "Plan: lighting (original sun)".
void BM_EffectsFrame1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const atmosphere::Sky sky(s.luts);
    auto with_effects = [](render::RelightSettings rs) {
        rs.lighting.shadows = rs.lighting.shafts = rs.lighting.flare = true;
        return rs;
    };
    const bool reuse = state.range(0) == 1;
    render::RelightPlan plan;
    render::RelightSettings plan_settings = with_effects({});
    plan_settings.sun.placement = render::SunPlacement::angles;
    if (reuse && !render::make_plan(s.cloudy.photo, s.cloudy.scene, sky, plan_settings, ctx, plan, nullptr, &s.clouds).is_ok()) {
        state.SkipWithError("plan failed");
        return;
    }
    render::Frame reused;
    run_frames(state, [&](const render::RelightSettings& base, StageTimings& t) {
        const render::RelightSettings rs = with_effects(base);
        if (reuse) return render::relight(plan, rs, ctx, reused, &t).is_ok();
        render::Frame f;
        return render::relight(s.cloudy.photo, s.cloudy.scene, sky, rs, ctx, f, &t, &s.clouds).is_ok();
    });
}
BENCHMARK(BM_EffectsFrame1210x907)->ArgName("plan_reused")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// The cloudy photo as the interactive preview renders it: quarter scale (302 x 227), the plan
// made once; keep (arg 0) and procedural clouds of coverage 0.4 (arg 1). The "Clouds" counters
// are the cloud pass's share (target: 20 ms on 2 cores).
void BM_CloudyPreview302x227(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const atmosphere::Sky sky(s.luts);
    render::RelightSettings plan_settings;
    plan_settings.sun.placement = render::SunPlacement::angles;
    plan_settings.quality.scale = 4;
    plan_settings.clouds.mode = state.range(0) == 0 ? "keep" : "procedural";
    plan_settings.clouds.coverage = 0.4;
    render::RelightPlan plan;
    if (!render::make_plan(s.cloudy.photo, s.cloudy.scene, sky, plan_settings, ctx, plan, nullptr, &s.clouds).is_ok()) {
        state.SkipWithError("plan failed");
        return;
    }
    render::Frame f;
    std::map<std::string, double> stage_ms;
    int k = 0;
    for (auto _ : state) {
        render::RelightSettings rs = plan_settings;
        rs.sun.azimuth_deg = -15.0;
        rs.sun.elevation_deg = 12.0 - 0.1 * (k++ % 50);
        StageTimings t;
        if (!render::relight(plan, rs, ctx, f, &t).is_ok()) {
            state.SkipWithError("relight failed");
            return;
        }
        for (const auto& [name, ms] : t.entries()) stage_ms[name] += ms;
    }
    for (const auto& [name, ms] : stage_ms)
        if (name.rfind("Clouds", 0) == 0) state.counters[name] = benchmark::Counter(ms / double(state.iterations()));
}
BENCHMARK(BM_CloudyPreview302x227)->ArgName("procedural")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// The interactive preview (issue 18's targets, 2 cores): quarter-scale frames (302 x 227) of a
// plan made once, the sun moving a little each frame: arg 0 the clear example photo (target
// <= 15 ms), 1 the cloudy photo with its clouds kept (<= 33 ms), 2 the same with shadows, shafts
// and flare (<= 50 ms).
void BM_PreviewFrame302x227(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const atmosphere::Sky sky(s.luts);
    const int kind = int(state.range(0));
    const Photo& photo = kind == 0 ? s.clear : s.cloudy;
    render::RelightSettings plan_settings;
    plan_settings.sun.placement = render::SunPlacement::angles;
    plan_settings.quality.scale = 4;
    if (kind == 2) plan_settings.lighting.shadows = plan_settings.lighting.shafts = plan_settings.lighting.flare = true;
    render::RelightPlan plan;
    if (!render::make_plan(photo.photo, photo.scene, sky, plan_settings, ctx, plan, nullptr, &s.clouds).is_ok()) {
        state.SkipWithError("plan failed");
        return;
    }
    render::Frame f;
    int k = 0;
    for (auto _ : state) {
        render::RelightSettings rs = plan_settings;
        rs.sun.azimuth_deg = -15.0;
        rs.sun.elevation_deg = 12.0 - 0.1 * (k++ % 50);
        if (!render::relight(plan, rs, ctx, f).is_ok()) {
            state.SkipWithError("relight failed");
            return;
        }
        benchmark::DoNotOptimize(f.image.data().data());
    }
}
BENCHMARK(BM_PreviewFrame302x227)->ArgName("clear0_cloudy1_effects2")->Arg(0)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// The editor's way from a preview frame to the screen (edit::Renderer): the mask-aware,
// photo-guided upsample of the 302 x 227 frame to the 1210 x 907 display and its 8-bit sRGB
// conversion. With BM_PreviewFrame302x227 it is the CPU side of the drag-to-screen latency.
void BM_PreviewToDisplay1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const atmosphere::Sky sky(s.luts);
    render::RelightSettings rs;
    rs.sun.placement = render::SunPlacement::angles;
    rs.sun.elevation_deg = 10.0;
    rs.quality.scale = 4;
    render::Frame f;
    if (!render::relight(s.cloudy.photo, s.cloudy.scene, sky, rs, ctx, f, nullptr, &s.clouds).is_ok()) {
        state.SkipWithError("relight failed");
        return;
    }
    const edit::Session session(s.cloudy.photo, s.cloudy.scene, s.luts, s.clouds, ctx);  // the guides at 1/4
    const ImageF &small_photo = session.photo_at(4), &small_alpha = session.alpha_at(4);
    ImageF shown;
    std::vector<std::uint8_t> bgr;
    // 0 the editor's fused path (upsample into bytes), 1 the float upsample alone, 2 the
    // conversion of a float frame alone.
    const int part = int(state.range(0));
    edit::upsample_frame(f.image, small_photo, small_alpha, s.cloudy.photo, s.cloudy.scene.sky_alpha, ctx, shown);
    for (auto _ : state) {
        if (part == 0)
            edit::upsample_frame_bgr8(f.image, small_photo, small_alpha, s.cloudy.photo, s.cloudy.scene.sky_alpha, ctx, bgr);
        if (part == 1)
            edit::upsample_frame(f.image, small_photo, small_alpha, s.cloudy.photo, s.cloudy.scene.sky_alpha, ctx, shown);
        if (part == 2) edit::to_bgr8(shown, bgr, ctx);
        benchmark::DoNotOptimize(bgr.data());
        benchmark::DoNotOptimize(shown.data().data());
    }
}
BENCHMARK(BM_PreviewToDisplay1210x907)->ArgName("fused0_upsample1_convert2")->Arg(0)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Frames of a sequence or an editing session: the plan made once, every frame into the same
// Frame (its buffers reused).
void BM_RelightSequenceFrame1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    const atmosphere::Sky sky(s.luts);
    render::RelightSettings plan_settings;
    plan_settings.sun.placement = render::SunPlacement::angles;
    render::RelightPlan plan;
    if (!render::make_plan(s.clear.photo, s.clear.scene, sky, plan_settings, ctx, plan, nullptr, &s.clouds).is_ok()) {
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

// A frame of `sunshift sequence` as it runs: the plan made once, the frame rendered and
// written to a file (8-bit PNG at zlib level 1 with the Sub filter, or half EXR, with the
// sequence's metadata), either in line
// (overlap 0) or through sequence::FrameWriter, frame N encoding while N + 1 renders (1, what
// the command does). items_per_second is frames/s. Args: photo 0 clear (the example), 1
// cloudy (palm island, its clouds kept and relit); format 0 PNG, 1 EXR.
void BM_SequenceFrame1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const Photo& p = state.range(0) == 0 ? s.clear : s.cloudy;
    const char* ext = state.range(1) == 0 ? ".png" : ".exr";
    const bool overlap = state.range(2) == 1;
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const atmosphere::Sky sky(s.luts);
    render::RelightSettings rs;
    rs.sun.placement = render::SunPlacement::angles;
    rs.sun.azimuth_deg = -15.0;
    rs.sun.elevation_deg = 12.0;
    render::RelightPlan plan;
    if (!render::make_plan(p.photo, p.scene, sky, rs, ctx, plan, nullptr, &s.clouds).is_ok()) {
        state.SkipWithError("plan failed");
        return;
    }
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sunshift-bench-sequence";
    std::filesystem::create_directories(dir);
    render::Frame frames[2];
    sequence::FrameWriter writer(ctx);
    io::WriteSettings ws;
    ws.metadata = {{"frame", "0"}, {"sequence_job", "0123456789abcdef"}, {"sequence_done", "1"}};
    ws.png_level = 1;  // as `sunshift sequence` writes
    ws.png_fast = true;
    int k = 0;
    bool ok = true;
    for (auto _ : state) {
        render::Frame& f = frames[k % 2];
        rs.sun.elevation_deg = 12.0 - 0.1 * (k % 50);
        ok = ok && render::relight(plan, rs, ctx, f).is_ok();
        const std::string path = (dir / ("f" + std::to_string(k % 4) + ext)).string();
        const ImageF& img = state.range(1) == 0 ? f.image : f.hdr;
        if (overlap) {
            const auto prev = writer.write(k, path, img, ws);
            ok = ok && (!prev || prev->status.is_ok());
        } else {
            ok = ok && io::write_image(path, img, nullptr, ws, ctx).is_ok();
        }
        ++k;
    }
    const auto last = writer.wait();
    if (!ok || (last && !last->status.is_ok())) state.SkipWithError("frame failed");
    std::filesystem::remove_all(dir);
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SequenceFrame1210x907)
    ->ArgNames({"cloudy", "exr", "overlap"})
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_MeanSkyColour1210x907(benchmark::State& state) {
    const Setup& s = setup();
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    for (auto _ : state) {
        const auto m = render::weighted_mean_rgb(s.clear.photo, s.clear.scene.sky_alpha, ctx);
        benchmark::DoNotOptimize(m);
    }
    state.SetItemsProcessed(state.iterations() * 1210 * 907);
}
BENCHMARK(BM_MeanSkyColour1210x907)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
