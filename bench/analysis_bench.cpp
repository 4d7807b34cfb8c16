// Analysis of one photo (sun click given, classical depth): the example photo at its size
// (2400 x 1600) and upscaled to 12 megapixels (4243 x 2829, bilinear), the target
// size. Each stage's mean time is reported as a counter (ms). Items are pixels.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>

using namespace sunshift;

namespace {

const io::LoadedImage& example() {
    static const io::LoadedImage img = [] {
        io::LoadedImage i;
        (void)io::read_image(SUNSHIFT_BENCH_PHOTO, i);
        return i;
    }();
    return img;
}

ImageF upscale(const ImageF& src, int w, int h) {
    ImageF out(w, h, 3);
    for (int y = 0; y < h; ++y) {
        const double fy = std::clamp((y + 0.5) * src.height() / h - 0.5, 0.0, src.height() - 1.001);
        const int y0 = int(fy);
        const float ty = float(fy - y0);
        for (int x = 0; x < w; ++x) {
            const double fx = std::clamp((x + 0.5) * src.width() / w - 0.5, 0.0, src.width() - 1.001);
            const int x0 = int(fx);
            const float tx = float(fx - x0);
            for (int c = 0; c < 3; ++c) {
                const float a = src.at(x0, y0, c) + tx * (src.at(x0 + 1, y0, c) - src.at(x0, y0, c));
                const float b = src.at(x0, y0 + 1, c) + tx * (src.at(x0 + 1, y0 + 1, c) - src.at(x0, y0 + 1, c));
                out.at(x, y, c) = a + ty * (b - a);
            }
        }
    }
    return out;
}

void run(benchmark::State& state, const ImageF& photo, double scale) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    io::ImageInfo info = example().info;
    info.path.clear();  // no file hash of a synthetic upscale
    analysis::AnalysisSettings s;
    s.sun.mode = analysis::SunMode::click;
    s.sun.click_x = 1196 * scale;
    s.sun.click_y = 663 * scale;
    std::map<std::string, double> stage_ms;
    for (auto _ : state) {
        StageTimings t;
        analysis::Scene sc;
        if (!analysis::analyze(photo, info, s, ctx, sc, &t).is_ok()) {
            state.SkipWithError("analysis failed");
            return;
        }
        for (const auto& [name, ms] : t.entries()) stage_ms[name] += ms;
        benchmark::DoNotOptimize(sc.sky_mask.data().data());
    }
    for (const auto& [name, ms] : stage_ms)
        state.counters[name] = benchmark::Counter(ms / double(state.iterations()));
    state.SetItemsProcessed(state.iterations() * photo.roi().npixels());
}

void BM_AnalyzeExample2400x1600(benchmark::State& state) { run(state, example().rgb, 1.0); }
BENCHMARK(BM_AnalyzeExample2400x1600)->ArgName("threads")->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Analyze12MP(benchmark::State& state) {
    static const ImageF big = upscale(example().rgb, 4243, 2829);
    run(state, big, 4243.0 / 2400.0);
}
BENCHMARK(BM_Analyze12MP)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
