// analyze(): every analysis step in order (see include/sunshift/analysis/analyze.h).
#include <sunshift/analysis/analyze.h>

#include <cmath>
#include <filesystem>

namespace sunshift::analysis {
namespace {

Status range(const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
        return Status::invalid_argument(std::string(name) + " = " + std::to_string(v) + " is outside [" +
                                        std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return Status::ok();
}

}  // namespace

Status validate(const AnalysisSettings& s) {
    SUNSHIFT_RETURN_IF_ERROR(range("sun search radius", s.sun.search_radius, 1e-4, 0.5));
    SUNSHIFT_RETURN_IF_ERROR(range("sun fill fraction", s.sun.fill_fraction, 0.05, 0.999));
    SUNSHIFT_RETURN_IF_ERROR(range("sun min seed luminance", s.sun.min_seed_luminance, 0.0, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sun min confidence", s.sun.min_confidence, 0.0, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon line support", s.horizon.min_line_support, 0.01, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon line tolerance", s.horizon.line_tolerance, 1e-4, 0.2));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon max roll", s.horizon.max_roll_deg, 0.0, 89.0));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon medium line tolerance", s.horizon.medium_line_tolerance, 1e-4, 0.2));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon medium line support", s.horizon.medium_line_support, 0.01, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon loose line tolerance", s.horizon.loose_line_tolerance, 1e-4, 0.2));
    SUNSHIFT_RETURN_IF_ERROR(range("horizon loose line support", s.horizon.loose_line_support, 0.01, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky path lambda", s.sky.path_lambda, 0.0, 100.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky path tau", s.sky.path_tau, 0.0, 10.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky path edge", s.sky.path_edge, 0.0, 100.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky path rise", s.sky.path_rise, 0.0, 100.0));
    if (s.horizon.angle_deg) SUNSHIFT_RETURN_IF_ERROR(range("--horizon-angle", *s.horizon.angle_deg, -89.0, 89.0));
    if (s.horizon.x1 && s.horizon.x2 && *s.horizon.x1 == *s.horizon.x2)
        return Status::invalid_argument("--horizon: the two points must differ in x");
    if (s.camera.vfov_deg) SUNSHIFT_RETURN_IF_ERROR(range("--vfov", *s.camera.vfov_deg, 1.0, 170.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky t_min", s.sky.t_min, 0.0, 2000.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky t_max", s.sky.t_max, s.sky.t_min, 2000.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky t_step", s.sky.t_step, 0.1, 1000.0));
    if ((s.sky.t_max - s.sky.t_min) / s.sky.t_step > 10000)
        return Status::invalid_argument("sky thresholds: more than 10000 steps");
    SUNSHIFT_RETURN_IF_ERROR(range("sky gamma", s.sky.gamma, 0.0, 100.0));
    SUNSHIFT_RETURN_IF_ERROR(range("--sky-blue-reset", s.sky.blue_reset, 0.0, 256.0));
    if (s.sky.median_size < 1 || s.sky.median_size > 999 || s.sky.median_size % 2 == 0)
        return Status::invalid_argument("--sky-median must be an odd number in [1, 999]");
    SUNSHIFT_RETURN_IF_ERROR(range("sky alpha radius", s.sky.alpha_radius, 0.0, 200.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sky alpha epsilon", s.sky.alpha_epsilon, 1e-8, 1.0));
    if (s.clouds.threshold) SUNSHIFT_RETURN_IF_ERROR(range("--cloud-threshold", *s.clouds.threshold, -1.0, 1.0));
    if (s.clouds.histogram_bins < 8 || s.clouds.histogram_bins > 65536)
        return Status::invalid_argument("cloud histogram bins must be in [8, 65536]");
    SUNSHIFT_RETURN_IF_ERROR(range("cloud blur sigma", s.clouds.blur_sigma, 0.0, 0.5));
    SUNSHIFT_RETURN_IF_ERROR(range("cloud noise scale", s.clouds.noise_scale, 1e-4, 1.0));
    if (s.clouds.noise_octaves < 1 || s.clouds.noise_octaves > 8)
        return Status::invalid_argument("cloud noise octaves must be in [1, 8]");
    SUNSHIFT_RETURN_IF_ERROR(range("sun min falloff", s.sun.min_falloff, -1.0, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sun min smoothness", s.sun.min_smoothness, 0.0, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sun min aureole drop", s.sun.min_aureole_drop, -1.0, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sun min aureole warming", s.sun.min_aureole_warming, -2.0, 2.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sun min white core", s.sun.min_white_core, 0.0, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("sun HDR min peak", s.sun.hdr_min_peak, 1.0, 1e9));
    SUNSHIFT_RETURN_IF_ERROR(range("sun HDR min ratio", s.sun.hdr_min_ratio, 1.0, 1e9));
    SUNSHIFT_RETURN_IF_ERROR(range("sun HDR fill fraction", s.sun.hdr_fill_fraction, 1e-6, 1.0));
    SUNSHIFT_RETURN_IF_ERROR(range("cloud texture factor", s.clouds.texture_factor, 1.01, 100.0));
    SUNSHIFT_RETURN_IF_ERROR(range("cloud shade ratio", s.clouds.shade_ratio, 0.01, 0.99));
    SUNSHIFT_RETURN_IF_ERROR(range("cloud smooth sky r2", s.clouds.smooth_sky_r2, 0.0, 1.01));
    SUNSHIFT_RETURN_IF_ERROR(range("cloud shade edge", s.clouds.shade_edge, 0.01, 1e6));
    SUNSHIFT_RETURN_IF_ERROR(range("depth camera height", s.depth.camera_height_m, 0.01, 10000.0));
    SUNSHIFT_RETURN_IF_ERROR(range("depth max distance", s.depth.max_distance_m, 10.0, 1e7));
    if (!(s.depth.f_end > 0 && s.depth.f_end < s.depth.c_start && s.depth.c_start <= s.depth.c_end &&
          s.depth.c_end < s.depth.sky_value && s.depth.sky_value <= 1.0))
        return Status::invalid_argument("depth refinement needs 0 < f_end < c_start <= c_end < sky_value <= 1");
    if (s.depth.source == DepthSource::file && s.depth.file.empty())
        return Status::invalid_argument("--depth needs a file");
    if (s.depth.source == DepthSource::model && s.depth.model.empty())
        return Status::invalid_argument("--depth-model needs a file");
    if (s.depth.model_input < 16 || s.depth.model_input > 4096)
        return Status::invalid_argument("--depth-model-size must be in [16, 4096]");
    return Status::ok();
}

Status analyze(const ImageF& linear, const io::ImageInfo& info, const AnalysisSettings& s,
               const ExecContext& ctx, Scene& scene, StageTimings* timings) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    const int w = linear.width(), h = linear.height();
    if (w < 32 || h < 32)
        return Status::bad_input("photo is " + std::to_string(w) + "x" + std::to_string(h) +
                                 ", analysis needs at least 32x32 pixels");
    if (linear.channels() != 3) return Status::internal("analyze: expects RGB");
    Scene sc;
    sc.width = w;
    sc.height = h;
    sc.settings = s;
    sc.photo_path = info.path;
    if (!info.path.empty() && std::filesystem::exists(info.path))
        SUNSHIFT_RETURN_IF_ERROR(file_content_hash(info.path, sc.photo_hash));

    ImageF display;
    {
        ScopedTimer t(timings, "Display encode");
        display = display_encode(linear, ctx);
    }
    SkyBorder border;
    {
        ScopedTimer t(timings, "Sky border sweep");
        border = find_sky_border(display, s.sky, ctx);
    }
    {
        ScopedTimer t(timings, "Horizon + camera");
        // Cloud that stopped the sweep early joins the sky. The horizon, which the border
        // decides, is found again unless the first one was trusted (and then limited the
        // extension) and no reflection was cut away. A skyline above ground that is cloud, or
        // a black silhouette, is not trusted (extend_sky_border walks past it).
        sc.horizon = estimate_horizon(border, w, h, s.horizon);
        const bool trusted = horizon_trusted(border, sc.horizon, h);
        border = extend_sky_border(display, border, sc.horizon, s.sky, s.horizon.max_roll_deg, ctx);
        if (((!trusted || border.cloud_below || border.silhouette_ground) && border.extended_px > 0) ||
            border.cut_px > 0)
            sc.horizon = estimate_horizon(border, w, h, s.horizon);
        // The border as one path over all columns; the horizon follows it.
        if (s.sky.refine) {
            border = refine_border_path(display, border, s.sky, ctx);
            if (border.path_moved_px > 0) sc.horizon = estimate_horizon(border, w, h, s.horizon);
        }
        // Hazy distant land that the border ran into joins the ground.
        border = trim_haze_band(display, border, sc.horizon, s.sky, ctx);
        if (border.haze_px > 0) sc.horizon = estimate_horizon(border, w, h, s.horizon);
        // Distant land that the blue reset let into the sky joins the ground. After the haze
        // band: where the land band's cut ramps between two levels, the haze search would
        // lift each ramp column to the far range's top on its own (a box edge once relit).
        border = cut_land_band(display, border, sc.horizon, s.sky, ctx);
        if (border.land_px > 0) sc.horizon = estimate_horizon(border, w, h, s.horizon);
        choose_vfov(s.camera, info, sc.camera);
        const std::string source = sc.camera.vfov_source;
        sc.camera = camera_from_horizon(sc.horizon, w, h, sc.camera.vfov_deg);
        sc.camera.vfov_source = source;
    }
    {
        ScopedTimer t(timings, "Sky mask + alpha");
        build_sky_mask(display, border, sc.horizon, s.sky, ctx, sc.sky_mask, sc.sky_alpha, sc.sky);
        sc.sky.extended = border.extended_px;
        sc.sky.cut = border.cut_px;
        sc.sky.path_moved = border.path_moved_px;
        sc.sky.haze = border.haze_px;
        sc.sky.land = border.land_px;
        sc.sky.cloud_ground = border.cloud_below;
    }
    {
        ScopedTimer t(timings, "Sun");
        // An HDR photo's radiance decides; an 8-bit one's (or a click, or --no-sun) goes to the
        // display-referred detector.
        if (s.sun.mode != SunMode::automatic || !detect_sun_radiance(linear, sc.sky_mask, s.sun, sc.sun, sc.sun_mask))
            SUNSHIFT_RETURN_IF_ERROR(detect_sun(display, sc.sky_mask, s.sun, ctx, sc.sun, sc.sun_mask));
    }
    {
        ScopedTimer t(timings, "Flare ghosts");
        sc.ghosts = detect_flare_ghosts(linear, sc.sky_alpha, sc.sun, s.sun, ctx);
    }
    {
        ScopedTimer t(timings, "Clouds (HYTA)");
        sc.clouds = detect_clouds(display, sc.sky_mask, s.clouds, ctx, sc.cloud_binary);
        correct_clouds_by_texture(display, sc.sky_mask, s.clouds, ctx, sc.cloud_binary, sc.clouds);
        correct_clouds_by_shade(display, sc.sky_mask, s.clouds, ctx, sc.cloud_binary, sc.clouds);
        // The sun is white (lambda_N ~ 0) but is not a cloud.
        for (std::size_t i = 0; i < sc.cloud_binary.size(); ++i)
            if (sc.sun_mask.data()[i] > 0.5f) sc.cloud_binary.data()[i] = 0.0f;
    }
    {
        ScopedTimer t(timings, "Soft cloud mask");
        sc.cloud_mask = soft_cloud_mask(sc.cloud_binary, sc.sky_alpha, s.clouds, ctx);
    }
    {
        ScopedTimer t(timings, "Depth");
        SUNSHIFT_RETURN_IF_ERROR(
            estimate_depth(linear, display, sc, s.depth, ctx, sc.depth, sc.depth_refined, sc.depth_info));
    }
    {
        ScopedTimer t(timings, "Statistics");
        sc.stats = color_statistics(linear, sc.sky_alpha, sc.sun_mask, ctx);
    }
    scene = std::move(sc);
    return Status::ok();
}

}  // namespace sunshift::analysis
