// The lighting effects' kernels at the paper's size (1210 x 907), 2 cores: the sun's shadow map
// (built from the example photo's depth grid, 2048^2) and its lookups at every surface pixel
// (PCF 3 x 3 with the receiver plane), and the lens flare over a frame. The shafts and the
// whole effects frame are in render_bench.cpp (BM_EffectsFrame1210x907).
#include <benchmark/benchmark.h>

#include <glm/geometric.hpp>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/parallel.h>
#include <sunshift/io/image_io.h>
#include <sunshift/lighting/flare.h>
#include <sunshift/lighting/shadow_map.h>

using namespace sunshift;

namespace {

struct Scene3d {
    lighting::SceneGeometry geometry;
    glm::dvec3 sun{0.0};
};

const Scene3d& scene3d() {
    static const Scene3d s = [] {
        Scene3d q;
        io::LoadedImage img;
        (void)io::read_image(SUNSHIFT_BENCH_PHOTO, img);
        const int w = 1210, h = 907;
        ImageF photo(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) photo.at(x, y, c) = img.rgb.at(x * img.rgb.width() / w, y * img.rgb.height() / h, c);
        io::ImageInfo info = img.info;
        info.path.clear();
        analysis::Scene sc;
        (void)analysis::analyze(photo, info, analysis::AnalysisSettings{}, ExecContext(), sc);
        CameraSettings cs;
        cs.vfov_deg = sc.camera.vfov_deg;
        cs.pitch_deg = sc.camera.pitch_deg;
        cs.roll_deg = sc.camera.roll_deg;
        q.geometry = lighting::reconstruct(sc.depth, sc.sky_alpha, PinholeCamera(cs, w, h), ExecContext());
        q.sun = direction_from_az_el(-30.0, 8.0);
        return q;
    }();
    return s;
}

void BM_ShadowMapBuild1210x907(benchmark::State& state) {
    const Scene3d& s = scene3d();
    const ExecContext ctx(ExecSettings{2, 64, 0});
    std::vector<float> storage;
    lighting::ShadowSettings st;
    st.map_size = int(state.range(0));
    for (auto _ : state) {
        lighting::ShadowMap map(s.geometry, s.sun, st, ctx, std::move(storage));
        benchmark::DoNotOptimize(map.triangles());
        storage = map.release_storage();
    }
}
BENCHMARK(BM_ShadowMapBuild1210x907)->ArgName("map")->Arg(2048)->Arg(1024)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_ShadowLookups1210x907(benchmark::State& state) {
    const Scene3d& s = scene3d();
    const ExecContext ctx(ExecSettings{2, 64, 0});
    lighting::ShadowSettings st;
    st.map_size = int(state.range(0));
    st.pcf_radius = int(state.range(1));
    const lighting::ShadowMap map(s.geometry, s.sun, st, ctx);
    const lighting::SceneGeometry& g = s.geometry;
    std::vector<float> vis(std::size_t(g.w) * std::size_t(g.h));
    for (auto _ : state) {
        parallel_tiles(Roi{0, 0, g.w, g.h}, ctx, [&](const Tile& t) {
            for (int y = t.roi.y0; y < t.roi.y1; ++y)
                for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                    if (!g.valid[std::size_t(y) * std::size_t(g.w) + std::size_t(x)]) continue;
                    vis[std::size_t(y) * std::size_t(g.w) + std::size_t(x)] = map.visibility(g.position.pixel(x, y), g.normal.pixel(x, y));
                }
        });
        benchmark::DoNotOptimize(vis.data());
    }
}
BENCHMARK(BM_ShadowLookups1210x907)->ArgNames({"map", "pcf"})->Args({2048, 1})->Args({1024, 1})->Args({2048, 0})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_LensFlare1210x907(benchmark::State& state) {
    const ExecContext ctx(ExecSettings{2, 64, 0});
    ImageF frame(1210, 907, 3, 0.2f);
    lighting::FlareInput in;
    in.sun_x = 400;
    in.sun_y = 300;
    for (auto _ : state) {
        benchmark::DoNotOptimize(lighting::add_flare(frame, in, lighting::FlareSettings{}, ctx));
    }
}
BENCHMARK(BM_LensFlare1210x907)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
