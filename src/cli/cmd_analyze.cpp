// `sunshift analyze PHOTO -o SCENE_DIR`: the one non-interactive stage (paper section 4):
// sun, horizon and camera, sky mask, clouds, depth and statistics, written as an editable
// scene bundle.
#include <cstdio>
#include <memory>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>

#include "analysis_options.h"
#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct AnalyzeOptions {
    CommonOptions common;
    std::string input;
    std::string output;
    AnalysisOptions analysis;
    bool timings = false;
};

int run_analyze(AnalyzeOptions& o) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    if (int rc = report(resolve_analysis(o.analysis))) return rc;
    const analysis::AnalysisSettings& s = o.analysis.settings;

    StageTimings timings;
    io::LoadedImage photo;
    {
        ScopedTimer t(&timings, "Decode + linearise");
        if (int rc = report(io::read_image(o.input, photo, o.analysis.read, ctx))) return rc;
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
        if (const std::string hint = sun_candidate_hint(scene.sun); !hint.empty()) std::printf("  %s\n", hint.c_str());
        if (scene.sun.radiance_ratio > 0.0)
            std::printf("  sun: decided by the HDR photo's radiance: sky peak %.0f times its median (a sun from %.0f)\n",
                        scene.sun.radiance_ratio, s.sun.hdr_min_ratio);
        for (const analysis::FlareGhost& g : scene.ghosts)
            std::printf("  flare ghost at (%.0f, %.0f), radius %.0f px, score %.1f\n", g.x, g.y, g.radius_px, g.score);
        std::printf("  horizon: %s (confidence %.2f), theta %.2f deg, y %.1f .. %.1f px; camera roll %.2f, pitch %.2f, vfov %.1f deg (%s)\n",
                    scene.horizon.method.c_str(), scene.horizon.confidence, scene.horizon.theta_deg, scene.horizon.y_left_px,
                    scene.horizon.y_right_px, scene.camera.roll_deg, scene.camera.pitch_deg,
                    scene.camera.vfov_deg, scene.camera.vfov_source.c_str());
        std::printf("  sky: %.1f %% of the image (%s), threshold t = %.0f; clouds: %.1f %% of the sky (%s, tau %.3f)\n",
                    100.0 * scene.sky.sky_fraction, scene.sky.status.c_str(), scene.sky.threshold,
                    100.0 * scene.clouds.cloud_fraction, scene.clouds.method.c_str(), scene.clouds.threshold);
        if (scene.sky.status == "no_sky") std::printf("  note: no sky found: the sky mask is empty\n");
        if (scene.sky.status == "all_sky")
            std::printf("  note: the photo is (nearly) all sky: the horizon is a guess below the frame (give --horizon if known)\n");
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
    add_analysis_options(*cmd, o->analysis);
    cmd->add_flag("--timings", o->timings, "Print the time of each stage in ms");
    add_common_options(*cmd, o->common);
    return [o] { return run_analyze(*o); };
}

}  // namespace sunshift::cli
