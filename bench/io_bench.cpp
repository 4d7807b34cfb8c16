// Image I/O: decode + linearise the example photo (2400 x 1600 JPEG), and encode to 8-bit
// sRGB PNG and half EXR. Items are pixels.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <sunshift/io/image_io.h>

using namespace sunshift;

namespace {

void BM_DecodeLinearise(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    std::int64_t pixels = 0;
    for (auto _ : state) {
        io::LoadedImage img;
        if (!io::read_image(SUNSHIFT_BENCH_PHOTO, img, {}, ctx).is_ok()) {
            state.SkipWithError("cannot read the example photo");
            return;
        }
        pixels = img.rgb.roi().npixels();
        benchmark::DoNotOptimize(img.rgb.data().data());
    }
    state.SetItemsProcessed(state.iterations() * pixels);
}
BENCHMARK(BM_DecodeLinearise)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Encode(benchmark::State& state, const char* ext) {
    const ExecContext ctx(ExecSettings{int(state.range(0)), 64, 0});
    io::LoadedImage img;
    if (!io::read_image(SUNSHIFT_BENCH_PHOTO, img, {}, ctx).is_ok()) {
        state.SkipWithError("cannot read the example photo");
        return;
    }
    const std::string path =
        (std::filesystem::temp_directory_path() / (std::string("sunshift_bench") + ext)).string();
    for (auto _ : state) {
        if (!io::write_image(path, img.rgb, nullptr, io::WriteSettings{}, ctx).is_ok()) {
            state.SkipWithError("write failed");
            return;
        }
    }
    std::remove(path.c_str());
    state.SetItemsProcessed(state.iterations() * img.rgb.roi().npixels());
}
BENCHMARK_CAPTURE(BM_Encode, png8, ".png")->ArgName("threads")->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Encode, exr_half, ".exr")->ArgName("threads")->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Encode, jpeg95, ".jpg")->ArgName("threads")->Arg(2)->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
