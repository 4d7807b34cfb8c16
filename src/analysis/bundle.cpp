// The scene bundle on disk (see include/sunshift/analysis/scene.h and the README's schema).
#include <sunshift/analysis/scene.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/color.h>

#include "imaging/filters.h"
#include <sunshift/io/atomic_file.h>

namespace sunshift::analysis {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kSkyMask = "sky_mask.png";
constexpr const char* kSkyAlpha = "sky_alpha.png";
constexpr const char* kSunMask = "sun_mask.png";
constexpr const char* kCloudBinary = "cloud_binary.png";
constexpr const char* kCloudMask = "cloud_mask.png";
constexpr const char* kDepth = "depth.exr";
constexpr const char* kDepthRefined = "depth_refined.exr";
constexpr const char* kOverlay = "overlay.png";

// A 1-channel (or RGB) map written as stored values, no colour encoding: PNG 8/16 bit, EXR
// float. Atomic.
Status write_map(const fs::path& path, const ImageF& img, OIIO::TypeDesc type) {
    io::AtomicFile file;
    SUNSHIFT_RETURN_IF_ERROR(file.open(path.string()));
    const bool exr = path.extension() == ".exr";
    auto out = OIIO::ImageOutput::create(exr ? "openexr" : "png");
    if (!out) return Status::internal(path.string() + ": no image writer");
    OIIO::ImageSpec spec(img.width(), img.height(), img.channels(), type);
    if (exr) spec.attribute("compression", "zip");
    // Level 1: masks and smooth maps compress nearly as well as at 6, in a third of the time.
    else spec.attribute("png:compressionLevel", 1);
    spec.attribute("oiio:ColorSpace", exr ? "linear" : "");
    spec.attribute("Software", "sunshift");
    if (!out->open(file.temp_path(), spec) ||
        !out->write_image(OIIO::TypeDesc::FLOAT, img.data().data()) || !out->close())
        return Status::io_error(path.string() + ": cannot write: " + out->geterror());
    return file.commit();
}

Status read_map(const fs::path& path, int w, int h, ImageF& img) {
    if (!fs::exists(path)) return Status::bad_input(path.string() + ": map missing from the scene bundle");
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) return Status::bad_input(path.string() + ": unreadable map (" + OIIO::geterror() + ")");
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != w || spec.height != h)
        return Status::bad_input(path.string() + ": map is " + std::to_string(spec.width) + "x" +
                                 std::to_string(spec.height) + ", the scene is " + std::to_string(w) +
                                 "x" + std::to_string(h));
    img = ImageF(w, h, 1);
    // First channel only: a map painted in an RGB editor still loads.
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, img.data().data()))
        return Status::bad_input(path.string() + ": corrupt map (" + in->geterror() + ")");
    for (float v : img.data())
        if (!std::isfinite(v)) return Status::bad_input(path.string() + ": map has NaN or infinite values");
    return Status::ok();
}

json settings_json(const AnalysisSettings& s) {
    json j;
    const char* sun_modes[] = {"auto", "click", "none"};
    j["sun"] = {{"mode", sun_modes[int(s.sun.mode)]}, {"click_x", s.sun.click_x},
                {"click_y", s.sun.click_y}, {"search_radius", s.sun.search_radius},
                {"fill_fraction", s.sun.fill_fraction}, {"min_seed_luminance", s.sun.min_seed_luminance},
                {"min_confidence", s.sun.min_confidence}, {"min_falloff", s.sun.min_falloff},
                {"min_smoothness", s.sun.min_smoothness}, {"min_aureole_drop", s.sun.min_aureole_drop},
                {"min_aureole_warming", s.sun.min_aureole_warming}, {"min_white_core", s.sun.min_white_core},
                {"ghosts", s.sun.ghosts},
                {"hdr_min_peak", s.sun.hdr_min_peak}, {"hdr_min_ratio", s.sun.hdr_min_ratio},
                {"hdr_fill_fraction", s.sun.hdr_fill_fraction},
                {"min_ghost_score", s.sun.min_ghost_score}};
    j["horizon"] = {{"min_line_support", s.horizon.min_line_support},
                    {"line_tolerance", s.horizon.line_tolerance}, {"max_roll_deg", s.horizon.max_roll_deg},
                    {"medium_line_tolerance", s.horizon.medium_line_tolerance},
                    {"medium_line_support", s.horizon.medium_line_support},
                    {"loose_line_tolerance", s.horizon.loose_line_tolerance},
                    {"loose_line_support", s.horizon.loose_line_support}};
    j["sky"] = {{"t_min", s.sky.t_min}, {"t_max", s.sky.t_max}, {"t_step", s.sky.t_step},
                {"gamma", s.sky.gamma}, {"blue_reset", s.sky.blue_reset},
                {"median_size", s.sky.median_size}, {"refine", s.sky.refine},
                {"not_sky_sigma", s.sky.not_sky_sigma}, {"is_sky_sigma", s.sky.is_sky_sigma},
                {"extend", s.sky.extend}, {"extend_texture", s.sky.extend_texture},
                {"extend_gap", s.sky.extend_gap}, {"barrier_support", s.sky.barrier_support},
                {"path", s.sky.path}, {"path_lambda", s.sky.path_lambda}, {"path_tau", s.sky.path_tau},
                {"path_edge", s.sky.path_edge}, {"path_rise", s.sky.path_rise},
                {"haze", s.sky.haze}, {"land_band", s.sky.land_band},
                {"alpha_radius", s.sky.alpha_radius}, {"alpha_epsilon", s.sky.alpha_epsilon}};
    j["clouds"] = {{"unimodal_std", s.clouds.unimodal_std}, {"unimodal_tau", s.clouds.unimodal_tau},
                   {"histogram_bins", s.clouds.histogram_bins}, {"blur_sigma", s.clouds.blur_sigma},
                   {"noise_scale", s.clouds.noise_scale}, {"noise_octaves", s.clouds.noise_octaves},
                   {"texture", s.clouds.texture}, {"texture_factor", s.clouds.texture_factor},
                   {"shade", s.clouds.shade}, {"shade_ratio", s.clouds.shade_ratio}, {"shade_edge", s.clouds.shade_edge}};
    if (s.clouds.threshold) j["clouds"]["threshold"] = *s.clouds.threshold;
    const char* kinds[] = {"metric", "inverse", "relative"};
    const char* sources[] = {"classical", "file", "model"};
    j["depth"] = {{"source", sources[int(s.depth.source)]}, {"file", s.depth.file},
                  {"kind", kinds[int(s.depth.kind)]}, {"model", s.depth.model},
                  {"camera_height_m", s.depth.camera_height_m}, {"max_distance_m", s.depth.max_distance_m},
                  {"f_end", s.depth.f_end}, {"c_start", s.depth.c_start}, {"c_end", s.depth.c_end},
                  {"sky_value", s.depth.sky_value}};
    return j;
}

template <class T>
T get_or(const json& j, const char* key, T fallback) {
    return j.contains(key) && !j[key].is_null() ? j[key].get<T>() : fallback;
}

}  // namespace

Status file_content_hash(const std::string& path, std::string& hash) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::bad_input(path + ": cannot read the photo");
    // FNV-1a over bytes, four byte-lanes... kept simple: 64-bit FNV-1a with a final mix.
    std::uint64_t h = 0xcbf29ce484222325ULL;
    std::vector<char> buf(1 << 20);
    while (in) {
        in.read(buf.data(), std::streamsize(buf.size()));
        const std::streamsize n = in.gcount();
        for (std::streamsize i = 0; i < n; ++i) h = (h ^ std::uint8_t(buf[std::size_t(i)])) * 0x100000001b3ULL;
    }
    char out[32];
    std::snprintf(out, sizeof out, "%016" PRIx64, h);
    hash = out;
    return Status::ok();
}

Status save_scene(const std::string& dir, const Scene& sc, const ImageF& linear_photo,
                  const ExecContext& ctx) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return Status::io_error(dir + ": cannot create the scene folder: " + ec.message());
    const fs::path d(dir);
    json j;
    j["schema"] = "sunshift-scene";
    j["version"] = kSceneSchemaVersion;
    // A relative photo path is stored relative to the bundle, not to today's working
    // directory: render-farm jobs and the editor open bundles from elsewhere.
    std::string photo = sc.photo_path;
    if (!photo.empty() && fs::path(photo).is_relative()) {
        const fs::path rel = fs::absolute(fs::path(photo), ec).lexically_normal().lexically_relative(
            fs::absolute(d, ec).lexically_normal());
        if (!ec && !rel.empty()) photo = rel.generic_string();
    }
    j["photo"] = {{"path", photo}, {"hash", sc.photo_hash}, {"width", sc.width}, {"height", sc.height}};
    j["sun"] = {{"present", sc.sun.present}, {"source", sc.sun.source}, {"x_px", sc.sun.x},
                {"y_px", sc.sun.y}, {"radius_px", sc.sun.radius_px}, {"area_px", sc.sun.area_px},
                {"clipped", sc.sun.clipped}, {"clipped_fraction", sc.sun.clipped_fraction},
                {"confidence", sc.sun.confidence}, {"peak_luminance", sc.sun.peak_luminance},
                {"falloff", sc.sun.falloff}, {"smoothness", sc.sun.smoothness},
                {"aureole_drop", sc.sun.aureole_drop}, {"aureole_warming", sc.sun.aureole_warming},
                {"radiance_ratio", sc.sun.radiance_ratio}, {"candidate_x_px", sc.sun.candidate_x},
                {"candidate_y_px", sc.sun.candidate_y}};
    // The flare ghosts: editable (delete one, or all, to keep them in the relit frames).
    json ghosts = json::array();
    for (const FlareGhost& g : sc.ghosts)
        ghosts.push_back({{"x_px", g.x}, {"y_px", g.y}, {"radius_px", g.radius_px}, {"score", g.score},
                          {"profile", g.profile}});
    j["sun"]["ghosts"] = ghosts;
    j["horizon"] = {{"theta_deg", sc.horizon.theta_deg}, {"rho_px", sc.horizon.rho_px},
                    {"y_left_px", sc.horizon.y_left_px}, {"y_right_px", sc.horizon.y_right_px},
                    {"method", sc.horizon.method}, {"support", sc.horizon.support},
                    {"confidence", sc.horizon.confidence}};
    j["camera"] = {{"roll_deg", sc.camera.roll_deg}, {"pitch_deg", sc.camera.pitch_deg},
                   {"vfov_deg", sc.camera.vfov_deg}, {"vfov_source", sc.camera.vfov_source}};
    j["sky"] = {{"threshold", sc.sky.threshold}, {"energy", sc.sky.energy},
                {"sky_fraction", sc.sky.sky_fraction}, {"status", sc.sky.status},
                {"refined_to_ground", sc.sky.refined_to_ground}, {"refined_to_sky", sc.sky.refined_to_sky},
                {"extended", sc.sky.extended}, {"cut", sc.sky.cut},
                {"path_moved", sc.sky.path_moved}, {"haze_trimmed", sc.sky.haze},
                {"land_cut", sc.sky.land},
                {"cloud_ground", sc.sky.cloud_ground}};
    j["clouds"] = {{"threshold", sc.clouds.threshold}, {"method", sc.clouds.method},
                   {"ratio_std", sc.clouds.ratio_std}, {"cloud_class_mean", sc.clouds.cloud_class_mean},
                   {"gradient_r2", sc.clouds.gradient_r2},
                   {"cloud_fraction", sc.clouds.cloud_fraction},
                   {"texture_applied", sc.clouds.texture_applied}, {"clear_texture", sc.clouds.clear_texture},
                   {"texture_to_cloud", sc.clouds.to_cloud_px}, {"shade_applied", sc.clouds.shade_applied},
                   {"shade_contrast", sc.clouds.shade_contrast}, {"shade_edge", sc.clouds.shade_edge},
                   {"shade_to_cloud", sc.clouds.shade_to_cloud_px}};
    j["depth"] = {{"source", sc.depth_info.source}, {"near_m", sc.depth_info.near_m}, {"far_m", sc.depth_info.far_m}};
    j["statistics"] = {{"sky_mean_rgb", sc.stats.sky_mean}, {"foreground_mean_rgb", sc.stats.foreground_mean},
                       {"sky_lab_mean", sc.stats.sky_lab_mean}, {"sky_lab_std", sc.stats.sky_lab_std},
                       {"sun_power", sc.stats.sun_power}};
    j["settings"] = settings_json(sc.settings);
    j["maps"] = {{"sky_mask", kSkyMask}, {"sky_alpha", kSkyAlpha}, {"sun_mask", kSunMask},
                 {"cloud_binary", kCloudBinary}, {"cloud_mask", kCloudMask}, {"depth", kDepth},
                 {"depth_refined", kDepthRefined}, {"overlay", kOverlay}};

    // The maps are independent files: write them in parallel (each PNG/EXR encoder is
    // single-threaded), then report the first failure in a fixed order.
    struct Job {
        const char* name;
        const ImageF* image;
        OIIO::TypeDesc type;
    };
    // The overlay is for people: at most 1600 px on its long side (a 12 MP PNG takes seconds).
    ImageF overlay;
    if (!linear_photo.empty()) {
        const int f = (std::max(sc.width, sc.height) + 1599) / 1600;
        overlay = display_encode(imaging::downsample(debug_overlay(linear_photo, sc), f, ctx), ctx);
    }
    const Job jobs[] = {{kSkyMask, &sc.sky_mask, OIIO::TypeDesc::UINT8},
                        {kSkyAlpha, &sc.sky_alpha, OIIO::TypeDesc::UINT16},
                        {kSunMask, &sc.sun_mask, OIIO::TypeDesc::UINT8},
                        {kCloudBinary, &sc.cloud_binary, OIIO::TypeDesc::UINT8},
                        {kCloudMask, &sc.cloud_mask, OIIO::TypeDesc::UINT16},
                        {kDepth, &sc.depth, OIIO::TypeDesc::FLOAT},
                        {kDepthRefined, &sc.depth_refined, OIIO::TypeDesc::HALF},
                        {kOverlay, &overlay, OIIO::TypeDesc::UINT8}};
    constexpr int kJobs = int(std::size(jobs));
    Status results[kJobs];
    imaging::parallel_ranges(kJobs, ctx, [&](int a, int b) {
        for (int i = a; i < b; ++i) {
            if (linear_photo.empty() && jobs[i].image == &overlay) continue;
            results[i] = write_map(d / jobs[i].name, *jobs[i].image, jobs[i].type);
        }
    });
    for (const Status& r : results) SUNSHIFT_RETURN_IF_ERROR(r);
    // scene.json last: a bundle with a scene.json is complete.
    return io::write_text_atomic((d / "scene.json").string(), j.dump(2) + "\n");
}

std::string resolve_photo_path(const std::string& dir, const Scene& sc) {
    const fs::path p(sc.photo_path);
    if (!p.is_relative()) return p.string();
    const fs::path in_bundle = fs::path(dir) / p;
    std::error_code ec;
    if (!fs::exists(in_bundle, ec) && fs::exists(p, ec)) return p.string();
    return in_bundle.string();
}

Status load_scene(const std::string& dir, Scene& sc, bool check_photo, const ExecContext& /*ctx*/) {
    const fs::path d(dir);
    const fs::path jp = d / "scene.json";
    if (!fs::exists(jp)) return Status::bad_input(dir + ": not a scene bundle (no scene.json)");
    json j;
    try {
        std::ifstream in(jp);
        j = json::parse(in);
    } catch (const std::exception& e) {
        return Status::bad_input(jp.string() + ": invalid JSON (" + e.what() + ")");
    }
    Scene s;
    try {
        if (j.value("schema", "") != "sunshift-scene")
            return Status::bad_input(jp.string() + ": not a sunshift scene");
        const int version = j.value("version", 0);
        if (version != kSceneSchemaVersion)
            return Status::bad_input(jp.string() + ": scene schema version " + std::to_string(version) +
                                     ", this sunshift reads " + std::to_string(kSceneSchemaVersion));
        const json& p = j.at("photo");
        s.photo_path = p.at("path").get<std::string>();
        s.photo_hash = p.at("hash").get<std::string>();
        s.width = p.at("width").get<int>();
        s.height = p.at("height").get<int>();
        if (s.width < 1 || s.height < 1) return Status::bad_input(jp.string() + ": bad photo size");
        const json& su = j.at("sun");
        s.sun.present = su.at("present").get<bool>();
        s.sun.source = get_or<std::string>(su, "source", "");
        s.sun.x = get_or(su, "x_px", 0.0);
        s.sun.y = get_or(su, "y_px", 0.0);
        s.sun.radius_px = get_or(su, "radius_px", 0.0);
        s.sun.area_px = get_or<std::int64_t>(su, "area_px", 0);
        s.sun.clipped = get_or(su, "clipped", false);
        s.sun.clipped_fraction = get_or(su, "clipped_fraction", 0.0);
        s.sun.confidence = get_or(su, "confidence", 0.0);
        s.sun.peak_luminance = get_or(su, "peak_luminance", 0.0);
        s.sun.falloff = get_or(su, "falloff", 0.0);
        s.sun.smoothness = get_or(su, "smoothness", -1.0);
        s.sun.aureole_drop = get_or(su, "aureole_drop", -1.0);
        s.sun.aureole_warming = get_or(su, "aureole_warming", 0.0);
        s.sun.radiance_ratio = get_or(su, "radiance_ratio", 0.0);
        s.sun.candidate_x = get_or(su, "candidate_x_px", -1.0);
        s.sun.candidate_y = get_or(su, "candidate_y_px", -1.0);
        s.ghosts.clear();
        if (su.contains("ghosts")) {
            constexpr std::size_t kProfile = FlareGhost::profile_size();
            for (const json& gj : su.at("ghosts")) {
                FlareGhost g;
                g.x = gj.at("x_px").get<double>();
                g.y = gj.at("y_px").get<double>();
                g.radius_px = gj.at("radius_px").get<double>();
                g.score = get_or(gj, "score", 0.0);
                g.profile = gj.at("profile").get<std::vector<float>>();
                if (!(g.radius_px > 0.0) || g.profile.size() != kProfile)
                    return Status::bad_input(jp.string() + ": a flare ghost needs radius_px > 0 and a profile of " +
                                             std::to_string(kProfile) + " numbers");
                for (float v : g.profile)
                    if (!std::isfinite(v) || v < 0.0f)
                        return Status::bad_input(jp.string() + ": a flare ghost's profile must be finite and >= 0");
                s.ghosts.push_back(std::move(g));
            }
        }
        // The horizon's crossings are the editable truth; theta, rho and the camera follow.
        const json& ho = j.at("horizon");
        const double yl = ho.at("y_left_px").get<double>(), yr = ho.at("y_right_px").get<double>();
        s.horizon = horizon_from_points(0.0, yl, double(s.width), yr, s.width, s.height);
        s.horizon.method = get_or<std::string>(ho, "method", "override");
        s.horizon.support = get_or(ho, "support", 0.0);
        s.horizon.confidence = get_or(ho, "confidence", 0.0);
        const json& ca = j.at("camera");
        const double vfov = ca.at("vfov_deg").get<double>();
        if (!(vfov > 0.0 && vfov < 179.0)) return Status::bad_input(jp.string() + ": camera.vfov_deg out of (0, 179)");
        s.camera = camera_from_horizon(s.horizon, s.width, s.height, vfov);
        s.camera.vfov_source = get_or<std::string>(ca, "vfov_source", "");
        if (j.contains("sky")) {
            const json& k = j["sky"];
            s.sky.threshold = get_or(k, "threshold", 0.0);
            s.sky.energy = get_or(k, "energy", 0.0);
            s.sky.sky_fraction = get_or(k, "sky_fraction", 0.0);
            s.sky.status = get_or<std::string>(k, "status", "");
        }
        if (j.contains("clouds")) {
            const json& c = j["clouds"];
            s.clouds.threshold = get_or(c, "threshold", 0.0);
            s.clouds.method = get_or<std::string>(c, "method", "");
            s.clouds.ratio_std = get_or(c, "ratio_std", 0.0);
            s.clouds.cloud_class_mean = get_or(c, "cloud_class_mean", -1.0);
            s.clouds.cloud_fraction = get_or(c, "cloud_fraction", 0.0);
            s.clouds.texture_applied = get_or(c, "texture_applied", false);
            s.clouds.clear_texture = get_or(c, "clear_texture", 0.0);
            s.clouds.to_cloud_px = get_or<std::int64_t>(c, "texture_to_cloud", 0);
            s.clouds.shade_applied = get_or(c, "shade_applied", false);
            s.clouds.shade_contrast = get_or(c, "shade_contrast", 0.0);
            s.clouds.shade_edge = get_or(c, "shade_edge", 0.0);
            s.clouds.shade_to_cloud_px = get_or<std::int64_t>(c, "shade_to_cloud", 0);
        }
        if (j.contains("statistics")) {
            const json& st = j["statistics"];
            const auto triple = [&](const char* key, std::array<double, 3>& v) {
                if (st.contains(key)) v = st.at(key).get<std::array<double, 3>>();
            };
            triple("sky_mean_rgb", s.stats.sky_mean);
            triple("foreground_mean_rgb", s.stats.foreground_mean);
            triple("sky_lab_mean", s.stats.sky_lab_mean);
            triple("sky_lab_std", s.stats.sky_lab_std);
            s.stats.sun_power = get_or(st, "sun_power", 0.0);
        }
        if (j.contains("depth")) {
            s.depth_info.source = get_or<std::string>(j["depth"], "source", "");
            s.depth_info.near_m = get_or(j["depth"], "near_m", 0.0);
            s.depth_info.far_m = get_or(j["depth"], "far_m", 0.0);
        }
    } catch (const std::exception& e) {
        return Status::bad_input(jp.string() + ": missing or malformed field (" + e.what() + ")");
    }
    if (check_photo) {
        std::string hash;
        const Status hs = file_content_hash(resolve_photo_path(dir, s), hash);
        if (!hs.is_ok()) return Status::bad_input(dir + ": the scene's photo " + s.photo_path + " cannot be read");
        if (hash != s.photo_hash)
            return Status::bad_input(dir + ": the photo " + s.photo_path +
                                     " changed since the analysis (content hash mismatch); analyse it again");
    }
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kSkyMask, s.width, s.height, s.sky_mask));
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kSkyAlpha, s.width, s.height, s.sky_alpha));
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kSunMask, s.width, s.height, s.sun_mask));
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kCloudBinary, s.width, s.height, s.cloud_binary));
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kCloudMask, s.width, s.height, s.cloud_mask));
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kDepth, s.width, s.height, s.depth));
    SUNSHIFT_RETURN_IF_ERROR(read_map(d / kDepthRefined, s.width, s.height, s.depth_refined));
    for (ImageF* m : {&s.sky_mask, &s.sun_mask, &s.cloud_binary})
        for (float& v : m->data()) v = v >= 0.5f ? 1.0f : 0.0f;
    for (ImageF* m : {&s.sky_alpha, &s.cloud_mask})
        for (float& v : m->data()) v = std::clamp(v, 0.0f, 1.0f);
    sc = std::move(s);
    return Status::ok();
}

ImageF debug_overlay(const ImageF& linear, const Scene& sc) {
    const int w = linear.width(), h = linear.height();
    ImageF out(w, h, 3);
    const double t = sc.horizon.theta_deg * std::numbers::pi / 180.0;
    const double thick = std::max(1.5, h / 400.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = linear.pixel(x, y);
            float* o = out.pixel(x, y);
            float c[3] = {p[0], p[1], p[2]};
            const float a = sc.sky_alpha.empty() ? 0.0f : sc.sky_alpha.at(x, y, 0);
            const float cl = sc.cloud_mask.empty() ? 0.0f : sc.cloud_mask.at(x, y, 0);
            const bool sun = !sc.sun_mask.empty() && sc.sun_mask.at(x, y, 0) > 0.5f;
            // Tints in linear light: sky toward blue, clouds toward white, sun yellow.
            const float sky_tint[3] = {0.05f, 0.15f, 0.9f};
            for (int k = 0; k < 3; ++k) {
                c[k] = c[k] * (1.0f - 0.45f * a) + 0.45f * a * sky_tint[k];
                c[k] = c[k] * (1.0f - 0.5f * cl) + 0.5f * cl * 1.0f;
            }
            if (sun) { c[0] = 1.0f; c[1] = 0.85f; c[2] = 0.0f; }
            const double dist = -std::sin(t) * (x + 0.5 - 0.5 * w) + std::cos(t) * (y + 0.5 - 0.5 * h) - sc.horizon.rho_px;
            if (std::fabs(dist) <= thick) { c[0] = 1.0f; c[1] = 0.0f; c[2] = 0.0f; }
            for (int k = 0; k < 3; ++k) o[k] = c[k];
        }
    return out;
}

}  // namespace sunshift::analysis
