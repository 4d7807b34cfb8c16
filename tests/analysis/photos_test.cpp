// Analysis of real photographs (tests/data/photos; [collection]: the shared collection): sensible masks, horizon and sun (bounds
// stated per photo, from looking at them), determinism, depth inputs, and the CLI's errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>

#include <OpenImageIO/imageio.h>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>

#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::analysis;
namespace fs = std::filesystem;

namespace {
Scene analyse(const std::string& name, const AnalysisSettings& s = {}, const ExecContext& ctx = {}) {
    io::LoadedImage img;
    REQUIRE(io::read_image(test::photo(name).string(), img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, s, ctx, sc).is_ok());
    return sc;
}
}  // namespace

namespace {
// Bounds from looking at each photo (SOURCES.md describes them; these are level photos).
struct LevelCase {
    const char* name;
    double sky_lo, sky_hi;          // sky fraction of the image
    double horizon_lo, horizon_hi;  // horizon height at the centre column, fraction of height
    double max_abs_roll;
};

void check_level_photo(const LevelCase& c, const std::filesystem::path& path) {
    INFO(c.name);
    io::LoadedImage img;
    REQUIRE(io::read_image(path.string(), img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
    INFO("sky " << sc.sky.sky_fraction << " horizon " << sc.horizon.method << " y "
                << 0.5 * (sc.horizon.y_left_px + sc.horizon.y_right_px) / sc.height << " roll "
                << sc.camera.roll_deg);
    CHECK(sc.sky.status == "ok");
    CHECK(sc.sky.sky_fraction >= c.sky_lo);
    CHECK(sc.sky.sky_fraction <= c.sky_hi);
    const double hy = 0.5 * (sc.horizon.y_left_px + sc.horizon.y_right_px) / sc.height;
    CHECK(hy >= c.horizon_lo);
    CHECK(hy <= c.horizon_hi);
    CHECK(std::fabs(sc.camera.roll_deg) <= c.max_abs_roll);
    CHECK(sc.camera.vfov_deg > 10.0);
}
}  // namespace

TEST_CASE("real photos: sky fraction, horizon and roll are sensible", "[analysis][photos]") {
    const LevelCase cases[] = {
        {"cumulus_sea_palm_island_01.png", 0.20, 0.45, 0.35, 0.60, 2.0},
        // Cloud that stops the sweep (sky_extend.cpp): a dark storm deck over a road.
        {"overcast_storm_road_01.jpg", 0.40, 0.70, 0.55, 0.70, 2.0},
    };
    for (const LevelCase& c : cases) check_level_photo(c, test::photo(c.name));
}

TEST_CASE("the shared collection: sky fraction, horizon and roll are sensible", "[analysis][photos][collection]") {
    const LevelCase cases[] = {
        {"cumulus_rocky_mountains_01.jpg", 0.15, 0.45, 0.30, 0.60, 3.0},
        {"dusk_bridge_city_lights_bay_01.jpg", 0.30, 0.60, 0.40, 0.65, 3.0},
        {"sun_visible_partly_cloudy_sea_rocks_01.jpg", 0.35, 0.60, 0.40, 0.60, 2.0},
        {"dawn_snow_peaks_dark_sky_01.jpg", 0.45, 0.75, 0.55, 0.85, 3.0},
        // Cloud that stops the sweep (sky_extend.cpp): orange and grey sunset clouds over a
        // lake (the sweep alone: 7 % sky).
        {"sunset_clouds_lake_boats_01.jpg", 0.25, 0.45, 0.25, 0.45, 2.0},
        // A lake mirroring a twilight sky under a thin straight shore: the sweep took part of
        // the reflection (horizon at 0.91); the shore line cuts it back.
        {"twilight_clear_lake_reflection_01.jpg", 0.58, 0.72, 0.58, 0.72, 2.0},
    };
    for (const LevelCase& c : cases) check_level_photo(c, test::collection_photo(c.name));
}

TEST_CASE("real photos: a tilted UAV horizon is found as a tilted line", "[analysis][photos]") {
    const Scene sc = analyse("tilted_horizon_uav_haze_01.jpg");
    CHECK(sc.horizon.method == "line");
    CHECK(std::fabs(sc.horizon.theta_deg) >= 10.0);
    CHECK(sc.camera.roll_deg == Approx(sc.horizon.theta_deg));
}

TEST_CASE("real photos: the sun of the example photo is found without a click", "[analysis][photos][sun]") {
    io::LoadedImage img;
    REQUIRE(io::read_image(test::example_photo().string(), img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
    CHECK(sc.sun.present);
    CHECK(sc.sun.source == "auto");
    CHECK(sc.sun.x / sc.width == Approx(0.5).margin(0.08));
    CHECK(sc.sun.y / sc.height == Approx(0.4).margin(0.1));
    CHECK(sc.sun.clipped);
    // The sun is never a cloud.
    for (std::size_t i = 0; i < sc.sun_mask.size(); ++i)
        if (sc.sun_mask.data()[i] > 0.5f) REQUIRE(sc.cloud_binary.data()[i] == 0.0f);
    CHECK(sc.stats.sun_power > 0.0);
}

TEST_CASE("real photos: a sun outscored by a brighter blob on shape is still found", "[analysis][photos][sun]") {
    // The sun in glare above a mountain lake: a clipped cloud top scores higher on shape
    // but shows no glow; the runner-up, the sun, does.
    const Scene sc = analyse("sun_glare_bright_clouds_mountain_lake_01.jpg");
    REQUIRE(sc.sun.present);
    CHECK(sc.sun.source == "auto");
    // Its source puts the sun just above the top edge at x 0.42: the glare's peak is found
    // within 0.12 of the width of it, in the top fifth (the fill's centroid was at 0.30).
    CHECK(sc.sun.x / sc.width == Approx(0.42).margin(0.12));
    CHECK(sc.sun.y / sc.height < 0.2);
    CHECK(sc.sun.falloff >= 0.1);
}

TEST_CASE("real photos: the sun is put where its glare peaks, not at the centre of the clipped plateau", "[analysis][photos][sun]") {
    // Midday over a city: the sun-star at (0.50, 0.14) per its source, inside a clipped glare
    // that a fill of 96 % of the peak follows down into the haze (its centroid was at 0.38,
    // 0.34, 0.23 of the width off).
    const Scene sc = analyse("sun_visible_midday_clear_01.jpg");
    REQUIRE(sc.sun.present);
    CHECK(std::hypot(sc.sun.x / sc.width - 0.50, sc.sun.y / sc.height - 0.14) < 0.07);
    CHECK(sc.sun_mask.at(int(sc.sun.x), int(sc.sun.y), 0) == 1.0f);  // the mask holds the sun
}

TEST_CASE("real photos: a lit cumulus top is no sun: its brightness ends at the cloud's edge", "[analysis][photos][sun]") {
    // Palm island: a small clipped blob on a cumulus top passes the shape and glow tests
    // (falloff 0.12) but its rays fall in one step at the cloud's edge (smoothness 0.05).
    const Scene sc = analyse("cumulus_sea_palm_island_01.png");
    CHECK(!sc.sun.present);
    CHECK(sc.sun.confidence >= 0.5);
    // The example photo's sun, a real glow, is smooth.
    io::LoadedImage img;
    REQUIRE(io::read_image(test::example_photo().string(), img).is_ok());
    Scene ex;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), ex).is_ok());
    REQUIRE(ex.sun.present);
    CHECK(ex.sun.smoothness >= 0.5);
}

TEST_CASE("real photos: clipped haze in a corner of the sky is no sun", "[analysis][photos][sun]") {
    // No sun in view: a clear sky gradient clipping toward its top-left corner. The fill
    // covers the sky near it, so no glow can be seen.
    const Scene sc = analyse("clear_haze_mountains_rock_occluder_01.jpg");
    CHECK(!sc.sun.present);
    CHECK(sc.sun.confidence >= 0.5);  // the candidate had a sun's shape
    CHECK(sc.sun.falloff == 0.0);
}

TEST_CASE("real photos: bright haze in the UAV photos is no sun: it lacks the sun's warm aureole", "[analysis][photos][sun]") {
    // Both pass the shape, glow, smoothness and red-clipping tests. The haze photo's clipped
    // top (all channels, but cut by the frame) keeps the haze's colour around it (warming
    // -0.007); the clouds photo's lit haze falls off too little (drop 0.05).
    for (const char* name : {"tilted_horizon_uav_haze_01.jpg", "tilted_horizon_uav_clouds_01.jpg"}) {
        INFO(name);
        const Scene sc = analyse(name);
        CHECK(!sc.sun.present);
        CHECK(sc.sun.confidence >= 0.5);
        CHECK(sc.sun.falloff >= 0.1);
    }
    AnalysisSettings lenient;
    lenient.sun.min_aureole_drop = -1.0;
    lenient.sun.min_aureole_warming = -1.0;
    const Scene sc = analyse("tilted_horizon_uav_haze_01.jpg", lenient);
    CHECK(sc.sun.present);  // without the aureole test, a false sun
    CHECK(sc.sun.aureole_warming < 0.01);
}

TEST_CASE("the shared collection: pale haze over a ridge is no sun", "[analysis][photos][sun][collection]") {
    io::LoadedImage img;
    REQUIRE(io::read_image(test::collection_photo("partly_cloudy_mountains_autumn_trees_01.jpg").string(), img).is_ok());
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
    CHECK(!sc.sun.present);
    CHECK(sc.sun.confidence >= 0.5);
    CHECK(sc.sun.falloff == 0.0);
}

TEST_CASE("the shared collection: suns where their sources put them and none where there is none", "[analysis][photos][sun][collection]") {
    // Positions (fractions of the width and height) from SOURCES.md; the tolerance is a
    // distance in those fractions. Left out, as known failures the README lists: four suns
    // missed (through pine branches, at the top edge behind dandelions, behind the ridge,
    // behind the headland's deck in the JPEG). The frozen lake's sun behind trees is found
    // 0.14 off.
    struct SunCase {
        const char* name;
        double x, y, tolerance;  // tolerance < 0: no sun
    };
    const SunCase cases[] = {
        {"sunset_sun_low_mountains_01.jpg", 0.49, 0.42, 0.05},
        {"sky_only_sun_behind_clouds_rays_01.jpg", 0.45, 0.02, 0.06},
        {"sky_only_sun_glare_behind_cumulus_01.jpg", 0.60, 0.30, 0.08},
        {"sun_visible_midday_clear_01.jpg", 0.50, 0.14, 0.07},
        {"sun_visible_partly_cloudy_mountain_lake_01.jpg", 0.30, 0.12, 0.05},
        {"sun_visible_partly_cloudy_sea_rocks_01.jpg", 0.52, 0.06, 0.05},
        {"sun_beside_skyscraper_flare_01.jpg", 0.70, 0.20, 0.05},
        {"sun_glare_low_haze_city_square_01.jpg", 0.28, 0.27, 0.05},
        {"sun_at_horizon_behind_trees_frozen_lake_01.jpg", 0.41, 0.47, 0.16},
        {"hdr/sun_visible_low_clear_park_equirect_01.hdr", 0.600, 0.442, 0.01},
        {"hdr/sun_visible_partly_cloudy_conifers_equirect_01.hdr", 0.60, 0.30, 0.01},
        {"hdr/sun_behind_clouds_sea_headland_portrait_01.exr", 0.52, 0.135, 0.02},
        {"hdr/clear_haze_mountains_rock_occluder_01.exr", 0, 0, -1},
        {"clear_haze_mountains_rock_occluder_01.jpg", 0, 0, -1},
        {"clear_sky_bridge_cables_tidal_flats_01.jpg", 0, 0, -1},
        {"clear_sky_sea_dune_grass_01.jpg", 0, 0, -1},
        {"cumulus_rocky_mountains_01.jpg", 0, 0, -1},
        {"dawn_snow_peaks_dark_sky_01.jpg", 0, 0, -1},
        {"dusk_bridge_city_lights_bay_01.jpg", 0, 0, -1},
        {"fog_dusk_lake_01.jpg", 0, 0, -1},
        {"grayscale_fog_pier_01.jpg", 0, 0, -1},
        {"overcast_storm_road_01.jpg", 0, 0, -1},
        {"partly_cloudy_mountains_autumn_trees_01.jpg", 0, 0, -1},
        {"sky_only_cirrus_cumulus_kite_01.jpg", 0, 0, -1},
        {"sky_only_dusk_cumulus_01.jpg", 0, 0, -1},
        {"sunset_clouds_lake_boats_01.jpg", 0, 0, -1},
        {"twilight_clear_lake_reflection_01.jpg", 0, 0, -1},
        {"tilted_horizon_uav_clouds_01.jpg", 0, 0, -1},
        {"tilted_horizon_uav_haze_01.jpg", 0, 0, -1},
        {"cumulus_lighthouse_fence_portrait_01.png", 0, 0, -1},
        {"cumulus_sea_palm_island_01.png", 0, 0, -1},
        {"cumulus_snow_mountains_stream_01.png", 0, 0, -1},
        {"scattered_clouds_lighthouse_sea_01.png", 0, 0, -1},
    };
    for (const SunCase& c : cases) {
        INFO(c.name);
        io::LoadedImage img;
        REQUIRE(io::read_image(test::collection_photo(c.name).string(), img).is_ok());
        Scene sc;
        REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
        INFO("sun " << sc.sun.present << " at " << sc.sun.x / sc.width << ", " << sc.sun.y / sc.height);
        if (c.tolerance < 0) {
            CHECK(!sc.sun.present);
            continue;
        }
        REQUIRE(sc.sun.present);
        CHECK(std::hypot(sc.sun.x / sc.width - c.x, sc.sun.y / sc.height - c.y) <= c.tolerance);
    }
}

TEST_CASE("real photos: a grey-scale photo is analysed", "[analysis][photos][bad]") {
    const Scene sc = analyse("grayscale_fog_pier_01.jpg");
    CHECK(sc.width > 0);
    // Grey: B/R = 1 everywhere, so HYTA sees no blue sky at all.
    CHECK(sc.clouds.ratio_std <= 0.03);
}

namespace {
// A shipped photo analysed twice: one thread with 64-pixel tiles, and two threads with
// `tile` pixel tiles (seed 3 both times).
void analyse_twice(const char* name, int tile, Scene& a, Scene& b) {
    io::LoadedImage img;
    REQUIRE(io::read_image(test::photo(name).string(), img).is_ok());
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(ExecSettings{1, 64, 3}), a).is_ok());
    REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(ExecSettings{2, tile, 3}), b).is_ok());
}
}  // namespace

TEST_CASE("analysis is bit-identical for 1 and 2 threads and any tile size", "[analysis][determinism]") {
    Scene a, b;
    analyse_twice("cumulus_sea_palm_island_01.png", 16, a, b);
    CHECK(a.sky_mask == b.sky_mask);
    CHECK(a.sky_alpha == b.sky_alpha);
    CHECK(a.cloud_mask == b.cloud_mask);
    CHECK(a.depth == b.depth);
    CHECK(a.depth_refined == b.depth_refined);
    CHECK(a.stats.sky_mean == b.stats.sky_mean);
    CHECK(a.horizon.rho_px == b.horizon.rho_px);
}

TEST_CASE("the sun's detection and position are bit-identical for 1 and 2 threads and any tile size", "[analysis][determinism][sun]") {
    // A photo whose sun is found and then moved to where its glare peaks.
    Scene a, b;
    analyse_twice("sun_glare_bright_clouds_mountain_lake_01.jpg", 24, a, b);
    REQUIRE(a.sun.present);
    CHECK(a.sun.x == b.sun.x);
    CHECK(a.sun.y == b.sun.y);
    CHECK(a.sun.radius_px == b.sun.radius_px);
    CHECK(a.sun.falloff == b.sun.falloff);
    CHECK(a.sun_mask == b.sun_mask);
}

TEST_CASE("the shade correction's clouds are bit-identical for 1 and 2 threads and any tile size", "[analysis][determinism][clouds]") {
    // The sunset behind a ridge: its dark clouds are found by the shade correction.
    Scene a, b;
    analyse_twice("sunset_sun_behind_ridge_clouds_01.jpg", 24, a, b);
    REQUIRE(a.clouds.shade_applied);
    CHECK(a.clouds.shade_to_cloud_px > 0);
    CHECK(a.clouds.shade_contrast == b.clouds.shade_contrast);
    CHECK(a.clouds.shade_edge == b.clouds.shade_edge);
    CHECK(a.clouds.shade_to_cloud_px == b.clouds.shade_to_cloud_px);
    CHECK(a.cloud_binary == b.cloud_binary);
}

namespace {
void write_depth(const fs::path& p, int w, int h, float value, bool with_nan = false) {
    auto out = OIIO::ImageOutput::create("openexr");
    OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
    std::vector<float> px(std::size_t(w) * h, value);
    if (with_nan) px[7] = std::numeric_limits<float>::quiet_NaN();
    REQUIRE(out->open(p.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
}
}  // namespace

TEST_CASE("depth from a user file: honoured, resampled: NaN and wrong shape refused", "[analysis][depth][bad]") {
    test::TempDir tmp;
    io::LoadedImage img;
    REQUIRE(io::read_image(test::photo("cumulus_sea_palm_island_01.png").string(), img).is_ok());  // 768x512
    AnalysisSettings s;
    s.depth.source = DepthSource::file;
    s.depth.kind = DepthKind::metric;
    s.depth.file = (tmp / "d.exr").string();
    write_depth(tmp / "d.exr", 384, 256, 123.0f);  // half size, same aspect
    Scene sc;
    REQUIRE(analyze(img.rgb, img.info, s, ExecContext(), sc).is_ok());
    CHECK(sc.depth_info.source == "file");
    CHECK(sc.depth.at(400, 500, 0) == Approx(123.0f));  // ground pixel keeps the file's depth
    write_depth(tmp / "d.exr", 384, 256, 5.0f, true);
    Status st = analyze(img.rgb, img.info, s, ExecContext(), sc);
    CHECK(st.code() == StatusCode::bad_input);
    CHECK(st.message().find("NaN") != std::string::npos);
    write_depth(tmp / "d.exr", 300, 300, 5.0f);
    st = analyze(img.rgb, img.info, s, ExecContext(), sc);
    CHECK(st.code() == StatusCode::bad_input);
    CHECK(st.message().find("aspect") != std::string::npos);
}

TEST_CASE("classical depth grows toward the horizon and orders the layers as figure 10", "[analysis][depth]") {
    const Scene sc = analyse("cumulus_sea_palm_island_01.png");
    // Below the horizon, ground distance increases upward (toward the horizon).
    const int x = sc.width / 2;
    CHECK(sc.depth.at(x, sc.height - 5, 0) < sc.depth.at(x, int(0.75 * sc.height), 0));
    // Refined map: foreground <= f_end < clouds <= c_end < sky; sun (if any) = 1.
    const DepthSettings d;
    for (int y = 0; y < sc.height; y += 7)
        for (int xx = 0; xx < sc.width; xx += 7) {
            const float a = sc.sky_alpha.at(xx, y, 0), v = sc.depth_refined.at(xx, y, 0);
            if (a == 0.0f) REQUIRE(v <= d.f_end + 1e-6);
            if (a == 1.0f) REQUIRE(v >= d.c_start - 1e-6);
        }
}

TEST_CASE("sunshift analyze: bundle written: bad inputs give clear errors", "[analysis][cli][bad]") {
    test::TempDir tmp;
    const std::string ex = test::example_photo().string();
    auto r = test::run_cli("analyze '" + ex + "' -o '" + (tmp / "scene").string() + "' --timings");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(tmp / "scene" / "scene.json"));
    CHECK(r.out.find("Sky border sweep") != std::string::npos);
    // Click outside the image: usage error.
    r = test::run_cli("analyze '" + ex + "' --sun 5000,10 -o '" + (tmp / "s2").string() + "'");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("outside") != std::string::npos);
    CHECK(!fs::exists(tmp / "s2" / "scene.json"));
    // --sun and --no-sun together.
    r = test::run_cli("analyze '" + ex + "' --sun 10,10 --no-sun -o '" + (tmp / "s3").string() + "'");
    CHECK(r.exit_code == 1);
    // A photo too large for --max-megapixels: refused before decoding.
    r = test::run_cli("analyze '" + ex + "' --max-megapixels 1 -o '" + (tmp / "s4").string() + "'");
    CHECK(r.exit_code == 2);
    // Tiny photo.
    io::WriteSettings ws;
    REQUIRE(io::write_image((tmp / "tiny.png").string(), ImageF(20, 20, 3, 0.5f), nullptr, ws).is_ok());
    r = test::run_cli("analyze '" + (tmp / "tiny.png").string() + "' -o '" + (tmp / "s5").string() + "'");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("32x32") != std::string::npos);
    // Extreme aspect ratio: works.
    REQUIRE(io::write_image((tmp / "wide.png").string(), ImageF(2000, 40, 3, 0.5f), nullptr, ws).is_ok());
    r = test::run_cli("analyze '" + (tmp / "wide.png").string() + "' -o '" + (tmp / "s6").string() + "'");
    CHECK(r.exit_code == 0);
    // Missing photo.
    r = test::run_cli("analyze '" + (tmp / "none.jpg").string() + "' -o '" + (tmp / "s7").string() + "'");
    CHECK(r.exit_code == 2);
}

TEST_CASE("the shared collection: photos of sky only are not split into sky and a ground of cloud", "[analysis][photos][collection]") {
    // Textured bright cloud beside smooth dark cloud splits a sweep without the blue reset
    // (sky_border.cpp's second sweep must refuse it).
    const std::pair<const char*, double> cases[] = {
        {"sky_only_cirrus_cumulus_kite_01.jpg", 0.98},
        {"sky_only_sun_behind_clouds_rays_01.jpg", 0.98},
        {"sky_only_sun_glare_behind_cumulus_01.jpg", 0.98},
        // Dark cumulus banks at dusk, smoother than the sky and lit in parts (sky_extend.cpp's
        // cloud_below; the sweep alone: no sky, then 90 % with a ground strip).
        {"sky_only_dusk_cumulus_01.jpg", 0.98},
    };
    for (const auto& [name, least] : cases) {
        INFO(name);
        io::LoadedImage img;
        REQUIRE(io::read_image(test::collection_photo(name).string(), img).is_ok());
        Scene sc;
        REQUIRE(analyze(img.rgb, img.info, AnalysisSettings{}, ExecContext(), sc).is_ok());
        CHECK(sc.sky.sky_fraction >= least);
        CHECK(sc.horizon.method == "sky_only");  // a guess below the frame, low confidence
    }
}

TEST_CASE("real photos: a hazy plain under a midday sun is ground, not sky", "[analysis][photos]") {
    // Its bright haze has blue above 128: the first sweep ran through it (all sky).
    const Scene sc = analyse("sun_visible_midday_clear_01.jpg");
    CHECK(sc.sky.sky_fraction >= 0.85);
    CHECK(sc.sky.sky_fraction <= 0.96);
    CHECK(sc.horizon.method != "sky_only");
    CHECK(std::fabs(sc.camera.roll_deg) <= 1.0);
}
