// `sunshift analyze PHOTO -o SCENE_DIR`: the one non-interactive stage (paper section 4):
// sun, horizon and camera, sky mask, clouds, depth and statistics, written as an editable
// scene bundle.
#include <cstdio>
#include <memory>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>

#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct AnalyzeOptions {
    CommonOptions common;
    std::string input;
    std::string output;
    std::string sun;        // "X,Y"
    bool no_sun = false;
    std::string horizon;    // "x1,y1,x2,y2"
    double horizon_angle = 0.0;
    double horizon_height = 0.0;
    bool angle_given = false, height_given = false;
    double vfov = 0.0;
    bool vfov_given = false;
    bool no_refine = false, no_extend = false;
    double cloud_threshold = 0.0;
    bool cloud_threshold_given = false;
    std::string depth_kind;
    bool timings = false;
    io::ReadSettings read;
    analysis::AnalysisSettings settings;
};

int run_analyze(AnalyzeOptions& o) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    analysis::AnalysisSettings& s = o.settings;
    if (int rc = report(sun_flags(o.sun, o.no_sun, s.sun))) return rc;
    if (!o.horizon.empty()) {
        double p[4];
        if (!parse_numbers(o.horizon, 4, p))
            return report(Status::invalid_argument("--horizon takes x1,y1,x2,y2 in pixels"));
        s.horizon.x1 = p[0];
        s.horizon.y1 = p[1];
        s.horizon.x2 = p[2];
        s.horizon.y2 = p[3];
    }
    if (o.angle_given != o.height_given)
        return report(Status::invalid_argument("--horizon-angle and --horizon-height go together"));
    if (o.angle_given) {
        s.horizon.angle_deg = o.horizon_angle;
        s.horizon.height_px = o.horizon_height;
    }
    if (o.vfov_given) s.camera.vfov_deg = o.vfov;
    if (o.no_refine) s.sky.refine = false;
    if (o.no_extend) s.sky.extend = false;
    if (o.cloud_threshold_given) s.clouds.threshold = o.cloud_threshold;
    if (!s.depth.file.empty() && !s.depth.model.empty())
        return report(Status::invalid_argument("--depth and --depth-model exclude each other"));
    if (!s.depth.file.empty()) s.depth.source = analysis::DepthSource::file;
    if (!s.depth.model.empty()) {
        s.depth.source = analysis::DepthSource::model;
        s.depth.kind = analysis::DepthKind::inverse;  // monocular networks predict inverse depth
    }
    if (!o.depth_kind.empty())
        s.depth.kind = o.depth_kind == "metric"    ? analysis::DepthKind::metric
                       : o.depth_kind == "inverse" ? analysis::DepthKind::inverse
                                                   : analysis::DepthKind::relative;
    if (int rc = report(analysis::validate(s))) return rc;

    StageTimings timings;
    io::LoadedImage photo;
    {
        ScopedTimer t(&timings, "Decode + linearise");
        if (int rc = report(io::read_image(o.input, photo, o.read, ctx))) return rc;
    }
    analysis::Scene scene;
    if (int rc = report(analysis::analyze(photo.rgb, photo.info, s, ctx, scene, &timings))) return rc;
    {
        ScopedTimer t(&timings, "Write bundle");
        if (int rc = report(analysis::save_scene(o.output, scene, photo.rgb, ctx))) return rc;
    }
    if (!o.common.quiet) {
        std::printf("wrote %s/scene.json (%dx%d)\n", o.output.c_str(), scene.width, scene.height);
        if (scene.sun.present)
            std::printf("  sun: %s at (%.1f, %.1f), radius %.1f px%s, confidence %.2f\n", scene.sun.source.c_str(),
                        scene.sun.x, scene.sun.y, scene.sun.radius_px, scene.sun.clipped ? ", clipped" : "",
                        scene.sun.confidence);
        else
            std::printf("  sun: none (%s; best candidate confidence %.2f)\n",
                        s.sun.mode == analysis::SunMode::none ? "--no-sun" : "not detected", scene.sun.confidence);
        std::printf("  horizon: %s, theta %.2f deg, y %.1f .. %.1f px; camera roll %.2f, pitch %.2f, vfov %.1f deg (%s)\n",
                    scene.horizon.method.c_str(), scene.horizon.theta_deg, scene.horizon.y_left_px,
                    scene.horizon.y_right_px, scene.camera.roll_deg, scene.camera.pitch_deg,
                    scene.camera.vfov_deg, scene.camera.vfov_source.c_str());
        std::printf("  sky: %.1f %% of the image (%s), threshold t = %.0f; clouds: %.1f %% of the sky (%s, tau %.3f)\n",
                    100.0 * scene.sky.sky_fraction, scene.sky.status.c_str(), scene.sky.threshold,
                    100.0 * scene.clouds.cloud_fraction, scene.clouds.method.c_str(), scene.clouds.threshold);
        if (scene.sky.status == "no_sky") std::printf("  note: no sky found: the sky mask is empty\n");
        if (scene.sky.status == "all_sky") std::printf("  note: the photo is (nearly) all sky\n");
    }
    if (o.timings) std::printf("%s", timings.table().c_str());
    return kExitOk;
}

}  // namespace

Status sun_flags(const std::string& click, bool no_sun, analysis::SunSettings& sun) {
    if (!click.empty() && no_sun) return Status::invalid_argument("--sun and --no-sun exclude each other");
    if (!click.empty()) {
        double xy[2];
        if (!parse_numbers(click, 2, xy)) return Status::invalid_argument("--sun takes X,Y in pixels");
        sun.mode = analysis::SunMode::click;
        sun.click_x = xy[0];
        sun.click_y = xy[1];
    } else if (no_sun) {
        sun.mode = analysis::SunMode::none;
    }
    return Status::ok();
}

RunFn add_analyze_command(CLI::App& app) {
    auto o = std::make_shared<AnalyzeOptions>();
    CLI::App* cmd = app.add_subcommand(
        "analyze", "Analyse a photo (sun, horizon, camera, sky, clouds, depth) into a scene bundle");
    cmd->add_option("photo", o->input, "The photograph (any format OpenImageIO reads)")->required();
    cmd->add_option("-o,--output", o->output, "Scene bundle folder to write")->required();
    cmd->add_option("--sun", o->sun, "The sun: a click X,Y (pixels); flood-fills the disc from there");
    cmd->add_flag("--no-sun", o->no_sun, "The photo shows no sun (it is placed only at render time)");
    cmd->add_option("--horizon", o->horizon, "Horizon override through two points x1,y1,x2,y2 (pixels)");
    cmd->add_option("--horizon-angle", o->horizon_angle,
                    "Horizon override: angle in degrees, positive descending to the right")
        ->each([o](const std::string&) { o->angle_given = true; });
    cmd->add_option("--horizon-height", o->horizon_height,
                    "Horizon override: row where it crosses the centre column (pixels)")
        ->each([o](const std::string&) { o->height_given = true; });
    cmd->add_option("--vfov", o->vfov, "Vertical field of view, degrees (default: EXIF, else 80)")
        ->each([o](const std::string&) { o->vfov_given = true; });
    cmd->add_option("--sky-blue-reset", o->settings.sky.blue_reset,
                    "Ignore gradients where blue exceeds this (8-bit); 256 disables")
        ->capture_default_str();
    cmd->add_option("--sky-median", o->settings.sky.median_size, "Median filter of the sky border (odd)")
        ->capture_default_str();
    cmd->add_option("--sky-gamma", o->settings.sky.gamma, "Weight of sky homogeneity in J_t")
        ->capture_default_str();
    cmd->add_flag("--no-sky-refine", o->no_refine, "Keep the paper's border mask (no colour refinement)");
    cmd->add_flag("--no-sky-extend", o->no_extend, "Do not extend the sky border through cloud that stopped the sweep");
    cmd->add_option("--cloud-threshold", o->cloud_threshold, "Fixed HYTA threshold tau on normalised B/R")
        ->each([o](const std::string&) { o->cloud_threshold_given = true; });
    cmd->add_option("--depth", o->settings.depth.file, "Depth map to use (any format OIIO reads)");
    cmd->add_option("--depth-kind", o->depth_kind, "What --depth/--depth-model values are")
        ->check(CLI::IsMember({"metric", "inverse", "relative"}));
    cmd->add_option("--depth-model", o->settings.depth.model, "ONNX monocular depth model (OpenCV dnn)");
    cmd->add_option("--depth-model-size", o->settings.depth.model_input, "Square input size of the model")
        ->capture_default_str();
    cmd->add_option("--camera-height", o->settings.depth.camera_height_m,
                    "Classical depth: camera height above the ground, m")
        ->capture_default_str();
    cmd->add_option("--max-megapixels", o->read.max_megapixels, "Refuse larger photos, before decoding")
        ->capture_default_str();
    cmd->add_flag("--timings", o->timings, "Print the time of each stage in ms");
    add_common_options(*cmd, o->common);
    return [o] { return run_analyze(*o); };
}

}  // namespace sunshift::cli
