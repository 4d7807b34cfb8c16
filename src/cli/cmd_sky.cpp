// `sunshift sky`: render the sky with no photograph (pinhole, lat-long HDRI or fisheye), in
// absolute linear Rec.709 radiance (luminance in cd/m^2).
#include <cstdio>
#include <map>
#include <memory>

#include <sunshift/atmosphere/render.h>
#include <sunshift/core/timer.h>
#include <sunshift/io/image_io.h>
#include <sunshift/post/exposure.h>

#include "args.h"
#include "atmosphere_options.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct SkyOptions {
    CommonOptions common;
    AtmosphereOptions atmosphere;
    atmosphere::SkyRenderSettings render;
    std::string projection = "equirect";
    bool no_sun_disk = false;
    std::string output;
    bool half = false;
    double exposure_ev = 0.0;
    bool exposure_given = false;
    bool timings = false;
};

int run_sky(SkyOptions& o, const std::string& command_line) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    if (int rc = report(io::check_output_path(o.output))) return rc;
    const std::map<std::string, atmosphere::Projection> projections = {
        {"pinhole", atmosphere::Projection::pinhole},
        {"equirect", atmosphere::Projection::equirect},
        {"fisheye", atmosphere::Projection::fisheye}};
    o.render.projection = projections.at(o.projection);
    o.render.sun_disk = !o.no_sun_disk;
    if (int rc = report(atmosphere::validate(o.render))) return rc;

    StageTimings timings;
    atmosphere::AtmosphereLuts luts;
    atmosphere::CacheOutcome cache;
    {
        ScopedTimer t(&timings, "Atmosphere LUTs");
        if (int rc = report(load_atmosphere(o.atmosphere, o.common.quiet, ctx, luts, &cache))) return rc;
    }
    ImageF image;
    {
        ScopedTimer t(&timings, "Sky rendering");
        const atmosphere::Sky sky(luts);
        if (int rc = report(atmosphere::render_sky(image, sky, o.render, ctx))) return rc;
    }
    io::OutputFormat format;
    (void)io::output_format_for(o.output, format);
    double ev = o.exposure_ev;
    if (format != io::OutputFormat::exr && !o.exposure_given) {
        post::ExposureSettings es;
        es.auto_exposure = true;
        ev = post::expose(image, es, ctx, /*skip_black=*/true);
    } else {
        post::scale_exposure(image, ev, ctx);
    }
    io::WriteSettings ws;
    ws.exr_type = o.half ? io::ExrType::half : io::ExrType::float32;
    ws.command_line = command_line;
    const auto& r = o.render;
    ws.metadata = {
        {"units", ev == 0.0 ? "linear Rec.709 radiance; 0.2126 R + 0.7152 G + 0.0722 B = luminance in cd/m^2"
                            : "linear Rec.709 radiance in cd/m^2 times 2^exposure_ev"},
        {"exposure_ev", std::to_string(ev)},
        {"projection", o.projection},
        {"sun_elevation_deg", std::to_string(r.sun_elevation_deg)},
        {"sun_azimuth_deg", std::to_string(r.sun_azimuth_deg)},
        {"altitude_m", std::to_string(r.altitude_m)},
        {"vfov_deg", std::to_string(r.camera.vfov_deg)},
        {"pitch_deg", std::to_string(r.camera.pitch_deg)},
        {"roll_deg", std::to_string(r.camera.roll_deg)},
        {"yaw_deg", std::to_string(r.camera.yaw_deg)},
        {"sun_disk", r.sun_disk ? "1" : "0"},
        {"sun_size_scale", std::to_string(r.sun_size_scale)},
        {"atmosphere", atmosphere::to_json(luts.settings)},
    };
    {
        ScopedTimer t(&timings, "Encode + write");
        if (int rc = report(io::write_image(o.output, image, nullptr, ws, ctx))) return rc;
    }
    if (!o.common.quiet)
        std::printf("wrote %s (%dx%d %s, sun at %.2f deg elevation; LUTs %s)\n", o.output.c_str(),
                    image.width(), image.height(), o.projection.c_str(), r.sun_elevation_deg,
                    cache.loaded ? "from cache" : "computed");
    if (o.timings) std::printf("%s", timings.table().c_str());
    return kExitOk;
}

}  // namespace

RunFn add_sky_command(CLI::App& app, const std::string& command_line) {
    auto o = std::make_shared<SkyOptions>();
    CLI::App* cmd = app.add_subcommand(
        "sky", "Render the sky with no photo: physically based, absolute radiance (cd/m^2)");
    cmd->add_option("-o,--output", o->output, "Output image (.exr keeps absolute float radiance)")
        ->required();
    cmd->add_option("--sun-elevation", o->render.sun_elevation_deg, "Sun elevation, degrees")
        ->capture_default_str();
    cmd->add_option("--sun-azimuth", o->render.sun_azimuth_deg,
                    "Sun azimuth, degrees (0 = the centre column of an equirect map)")
        ->capture_default_str();
    cmd->add_option("--altitude", o->render.altitude_m, "Camera altitude above the ground, m")
        ->capture_default_str();
    cmd->add_option("--width", o->render.width, "Image width")->capture_default_str();
    cmd->add_option("--height", o->render.height, "Image height")->capture_default_str();
    cmd->add_option("--projection", o->projection, "pinhole, equirect (lat-long HDRI) or fisheye")
        ->capture_default_str()
        ->check(CLI::IsMember({"pinhole", "equirect", "fisheye"}));
    cmd->add_option("--vfov", o->render.camera.vfov_deg, "Pinhole: vertical field of view, degrees")
        ->capture_default_str();
    cmd->add_option("--pitch", o->render.camera.pitch_deg, "Pinhole: view elevation, degrees")
        ->capture_default_str();
    cmd->add_option("--roll", o->render.camera.roll_deg, "Pinhole: roll, degrees")->capture_default_str();
    cmd->add_option("--yaw", o->render.camera.yaw_deg, "Pinhole: view azimuth, degrees")
        ->capture_default_str();
    cmd->add_flag("--no-sun-disk", o->no_sun_disk, "Leave out the sun disc");
    cmd->add_option("--sun-size", o->render.sun_size_scale, "Sun disc size scale (same irradiance)")
        ->capture_default_str();
    cmd->add_flag("--half", o->half, "EXR: half floats (the sun disc is then clamped to 65504)");
    cmd->add_option("--exposure", o->exposure_ev,
                    "Exposure in stops before writing (display formats default to auto exposure)")
        ->each([o](const std::string&) { o->exposure_given = true; });
    cmd->add_flag("--timings", o->timings, "Print the time of each stage in ms");
    add_atmosphere_options(*cmd, o->atmosphere);
    add_common_options(*cmd, o->common);
    return [o, command_line] { return run_sky(*o, command_line); };
}

}  // namespace sunshift::cli
