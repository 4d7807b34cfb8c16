#include "analysis_options.h"

#include "args.h"
#include "commands.h"

namespace sunshift::cli {

void add_analysis_options(CLI::App& cmd_ref, AnalysisOptions& o) {
    CLI::App* cmd = &cmd_ref;
    cmd->add_option("--sun", o.sun, "The sun: a click X,Y (pixels); flood-fills the disc from there");
    cmd->add_flag("--no-sun", o.no_sun, "The photo shows no sun (it is placed only at render time)");
    cmd->add_option("--horizon", o.horizon, "Horizon override through two points x1,y1,x2,y2 (pixels)");
    cmd->add_option("--horizon-angle", o.horizon_angle,
                    "Horizon override: angle in degrees, positive descending to the right")
        ->each([&o](const std::string&) { o.angle_given = true; });
    cmd->add_option("--horizon-height", o.horizon_height,
                    "Horizon override: row where it crosses the centre column (pixels)")
        ->each([&o](const std::string&) { o.height_given = true; });
    cmd->add_option("--vfov", o.vfov, "Vertical field of view, degrees (default: EXIF, else 80)")
        ->each([&o](const std::string&) { o.vfov_given = true; });
    cmd->add_option("--sky-blue-reset", o.settings.sky.blue_reset,
                    "Ignore gradients where blue exceeds this (8-bit); 256 disables")
        ->capture_default_str();
    cmd->add_option("--sky-median", o.settings.sky.median_size, "Median filter of the sky border (odd)")
        ->capture_default_str();
    cmd->add_option("--sky-gamma", o.settings.sky.gamma, "Weight of sky homogeneity in J_t")
        ->capture_default_str();
    cmd->add_flag("--no-sky-refine", o.no_refine, "Keep the paper's border mask (no colour refinement)");
    cmd->add_flag("--no-sky-extend", o.no_extend, "Do not extend the sky border through cloud that stopped the sweep");
    cmd->add_flag("--no-sky-path", o.no_path,
                  "Keep the per-column border (no optimal path over all columns by colour, texture and edges)");
    cmd->add_flag("--no-sky-haze", o.no_haze,
                  "Keep a band of hazy distant land above the border as sky (it otherwise joins the ground)");
    cmd->add_flag("--no-sky-land", o.no_land,
                  "Keep distant land inside the sky (a textured band darker than the sky, across the frame) as sky");
    cmd->add_flag("--no-ghosts", o.no_ghosts,
                  "Keep the photo's lens-flare ghosts (they are otherwise found and taken off the ground once the sun moves)");
    cmd->add_option("--cloud-threshold", o.cloud_threshold, "Fixed HYTA threshold tau on normalised B/R")
        ->each([&o](const std::string&) { o.cloud_threshold_given = true; });
    cmd->add_flag("--no-cloud-texture", o.no_cloud_texture,
                  "Clouds by HYTA's colour test only (no texture correction: textured grey-blue sky is cloud)");
    cmd->add_flag("--no-cloud-shade", o.no_cloud_shade,
                  "No shade correction (otherwise sky far darker in blue than the clear sky beside it, across a sharp edge, is cloud: shaded bases, dark decks)");
    cmd->add_option("--depth", o.settings.depth.file, "Depth map to use (any format OIIO reads)");
    cmd->add_option("--depth-kind", o.depth_kind, "What --depth/--depth-model values are")
        ->check(CLI::IsMember({"metric", "inverse", "relative"}));
    cmd->add_option("--depth-model", o.settings.depth.model, "ONNX monocular depth model (OpenCV dnn)");
    cmd->add_option("--depth-model-size", o.settings.depth.model_input, "Square input size of the model")
        ->capture_default_str();
    cmd->add_option("--camera-height", o.settings.depth.camera_height_m,
                    "Classical depth: camera height above the ground, m")
        ->capture_default_str();
    cmd->add_option("--max-megapixels", o.read.max_megapixels, "Refuse larger photos, before decoding")
        ->capture_default_str();
}

bool analysis_options_given(const CLI::App& cmd) {
    for (const char* name : {"--sun", "--no-sun", "--horizon", "--horizon-angle", "--horizon-height", "--vfov", "--sky-blue-reset", "--sky-median", "--sky-gamma", "--no-sky-refine", "--no-sky-extend", "--no-sky-path", "--no-sky-haze", "--no-sky-land", "--no-ghosts", "--cloud-threshold", "--no-cloud-texture", "--no-cloud-shade", "--depth", "--depth-kind", "--depth-model", "--depth-model-size", "--camera-height", "--max-megapixels"})
        if (cmd.count(name) > 0) return true;
    return false;
}

Status resolve_analysis(AnalysisOptions& o) {
    analysis::AnalysisSettings& s = o.settings;
    SUNSHIFT_RETURN_IF_ERROR(sun_flags(o.sun, o.no_sun, s.sun));
    if (!o.horizon.empty()) {
        double p[4];
        if (!parse_numbers(o.horizon, 4, p))
            return Status::invalid_argument("--horizon takes x1,y1,x2,y2 in pixels");
        s.horizon.x1 = p[0];
        s.horizon.y1 = p[1];
        s.horizon.x2 = p[2];
        s.horizon.y2 = p[3];
    }
    if (o.angle_given != o.height_given)
        return Status::invalid_argument("--horizon-angle and --horizon-height go together");
    if (o.angle_given) {
        s.horizon.angle_deg = o.horizon_angle;
        s.horizon.height_px = o.horizon_height;
    }
    if (o.vfov_given) s.camera.vfov_deg = o.vfov;
    if (o.no_refine) s.sky.refine = false;
    if (o.no_extend) s.sky.extend = false;
    if (o.no_path) s.sky.path = false;
    if (o.no_haze) s.sky.haze = false;
    if (o.no_land) s.sky.land_band = false;
    if (o.no_ghosts) s.sun.ghosts = false;
    if (o.cloud_threshold_given) s.clouds.threshold = o.cloud_threshold;
    if (o.no_cloud_texture) s.clouds.texture = false;
    if (o.no_cloud_shade) s.clouds.shade = false;
    if (!s.depth.file.empty() && !s.depth.model.empty())
        return Status::invalid_argument("--depth and --depth-model exclude each other");
    if (!s.depth.file.empty()) s.depth.source = analysis::DepthSource::file;
    if (!s.depth.model.empty()) {
        s.depth.source = analysis::DepthSource::model;
        s.depth.kind = analysis::DepthKind::inverse;  // monocular networks predict inverse depth
    }
    if (!o.depth_kind.empty())
        s.depth.kind = o.depth_kind == "metric"    ? analysis::DepthKind::metric
                       : o.depth_kind == "inverse" ? analysis::DepthKind::inverse
                                                   : analysis::DepthKind::relative;
    return analysis::validate(s);
}

std::string sun_candidate_hint(const analysis::SunObservation& sun) {
    if (sun.present || sun.source != "none" || sun.candidate_x < 0.0 || sun.confidence < 0.5 || sun.falloff != 0.0)
        return {};
    // Not the blob's place: the best-shaped blob is not always the sun (through branches the
    // sun's clipped glare merges with the sky's and is no longer round; a patch of sky between
    // two branches can be rounder).
    return "sun: none found, but the sky has round clipped blobs whose glow could not be tested (the sky "
           "around them is hidden); if the photo shows the sun, give it with --sun X,Y";
}

}  // namespace sunshift::cli
