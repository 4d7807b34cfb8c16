// `sunshift render INPUT -o OUT`: the main job. INPUT is a photo (analysed inline) or a
// scene bundle folder; the sun goes where the placement flags say; the relit photo is
// written tone mapped (PNG/JPEG/TIFF) or linear (--hdr, EXR), with every layer in --aovs.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include <tbb/parallel_for.h>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>
#include <sunshift/render/relight.h>

#include "analysis_options.h"
#include "args.h"
#include "atmosphere_options.h"
#include "cloud_options.h"
#include "lighting_options.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct RenderOptions {
    CommonOptions common;
    AtmosphereOptions atmosphere;
    CloudOptions clouds;
    LightingOptions lighting;
    std::string input, output, aovs, strip;
    AnalysisOptions analysis;  ///< photo input: analysed inline with these
    bool analysis_given = false;
    std::string sun_to, sun_delta, original_sun;
    double sun_elevation = 0.0, sun_azimuth = 0.0;
    bool elevation_given = false, azimuth_given = false;
    bool no_transfer = false, no_hunt = false, no_sun_disc = false, no_glare = false, hdr = false, timings = false;
    std::string scale = "1";  ///< --scale 1|0.5|0.25 (or 2|4)
    bool preview = false;     ///< --preview: --scale 0.25
    render::RelightSettings relight;
};

// A layer as linear EXR: 3 channels as they are; 1 channel as grey; 2 channels (the cloud
// depth: transmittance, metres) into R and G, B zero.
Status write_linear(const std::string& path, const ImageF& img, const std::string& cmd, const ExecContext& ctx) {
    io::WriteSettings ws;
    ws.exr_type = io::ExrType::float32;
    ws.command_line = cmd;
    if (img.channels() == 3) return io::write_image(path, img, nullptr, ws, ctx);
    const int n = img.channels();
    ImageF rgb(img.width(), img.height(), 3, 0.0f);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < 3; ++c)
                if (n == 1 || c < n) rgb.at(x, y, c) = img.at(x, y, n == 1 ? 0 : c);
    return io::write_image(path, rgb, nullptr, ws, ctx);
}

int run_render(RenderOptions& o, const std::string& command_line) {
    namespace fs = std::filesystem;
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    if (int rc = report(io::check_output_path(o.output))) return rc;
    render::RelightSettings& rs = o.relight;
    const int given = int(!o.sun_to.empty()) + int(!o.sun_delta.empty()) + int(o.elevation_given || o.azimuth_given);
    if (given > 1) return report(Status::invalid_argument("use one of --sun-to, --sun-delta, --sun-elevation/--sun-azimuth"));
    if (!o.sun_to.empty()) {
        double xy[2];
        if (!parse_numbers(o.sun_to, 2, xy)) return report(Status::invalid_argument("--sun-to takes X,Y in pixels"));
        rs.sun.placement = render::SunPlacement::pixel;
        rs.sun.x_px = xy[0];
        rs.sun.y_px = xy[1];
    } else if (!o.sun_delta.empty()) {
        double d[2];
        if (!parse_numbers(o.sun_delta, 2, d)) return report(Status::invalid_argument("--sun-delta takes dEl,dAz in degrees"));
        rs.sun.placement = render::SunPlacement::delta;
        rs.sun.elevation_deg = d[0];
        rs.sun.azimuth_deg = d[1];
    } else if (o.elevation_given || o.azimuth_given) {
        if (!(o.elevation_given && o.azimuth_given))
            return report(Status::invalid_argument("--sun-elevation and --sun-azimuth go together"));
        rs.sun.placement = render::SunPlacement::angles;
        rs.sun.elevation_deg = o.sun_elevation;
        rs.sun.azimuth_deg = o.sun_azimuth;
    }
    if (!o.original_sun.empty()) {
        double ea[2];
        if (!parse_numbers(o.original_sun, 2, ea) || ea[0] < -90.0 || ea[0] > 90.0)
            return report(Status::invalid_argument("--original-sun takes EL,AZ in degrees (elevation in [-90, 90])"));
        rs.sun.default_elevation_deg = ea[0];
        rs.sun.default_azimuth_deg = ea[1];
        rs.sun.guess_original = false;
    }
    rs.transfer.enabled = !o.no_transfer;
    rs.keep_aovs = !o.aovs.empty();
    rs.foreground.hunt = !o.no_hunt;
    rs.sun.disc = !o.no_sun_disc;
    rs.glare.enabled = !o.no_glare;
    if (o.preview && o.scale != "1" && o.scale != "0.25" && o.scale != "4")
        return report(Status::invalid_argument("--preview is a quarter-size frame: it cannot go with --scale " + o.scale));
    rs.quality.scale = o.preview ? 4 : (o.scale == "0.5" || o.scale == "2") ? 2 : (o.scale == "0.25" || o.scale == "4") ? 4 : 1;
    if (int rc = report(resolve_lighting(o.lighting, rs.lighting))) return rc;
    if (int rc = report(render::validate(rs))) return rc;

    StageTimings timings;
    analysis::Scene scene;
    io::LoadedImage photo;
    const bool bundle = fs::is_directory(o.input);
    if (bundle && o.analysis_given)
        return report(Status::invalid_argument(
            "analysis options (--sun, --horizon, --vfov, --sky-*, --cloud-threshold, --depth*, ...) apply to a "
            "photo input; a scene bundle was analysed already: re-run `sunshift analyze` or edit its scene.json"));
    if (!bundle)
        if (int rc = report(resolve_analysis(o.analysis))) return rc;
    if (bundle) {
        ScopedTimer t(&timings, "Load scene bundle");
        if (int rc = report(analysis::load_scene(o.input, scene, true, ctx))) return rc;
        if (int rc = report(io::read_image(analysis::resolve_photo_path(o.input, scene), photo, {}, ctx))) return rc;
    } else {
        {
            ScopedTimer t(&timings, "Decode + linearise");
            if (int rc = report(io::read_image(o.input, photo, o.analysis.read, ctx))) return rc;
        }
        StageTimings analysis_t;
        if (int rc = report(analysis::analyze(photo.rgb, photo.info, o.analysis.settings, ctx, scene, &analysis_t)))
            return rc;
        timings.add("Analysis (inline)", analysis_t.total_ms());
        // The relit frame guesses the original sun when the photo shows none: say so when
        // one was probably there.
        if (const std::string hint = sun_candidate_hint(scene.sun); !hint.empty() && !o.common.quiet)
            std::fprintf(stderr, "sunshift: %s\n", hint.c_str());
    }
    atmosphere::AtmosphereLuts luts;
    {
        ScopedTimer t(&timings, "Atmosphere LUTs");
        if (int rc = report(load_atmosphere(o.atmosphere, o.common.quiet, ctx, luts))) return rc;
    }
    const atmosphere::Sky sky(luts);
    render::CloudResources cloud_resources;
    {
        ScopedTimer t(&timings, "Cloud noise");
        if (int rc = report(resolve_clouds(o.clouds, o.atmosphere, photo.rgb.width(), photo.rgb.height(), ctx,
                                           rs.clouds, cloud_resources)))
            return rc;
    }
    render::RelightPlan plan;
    if (int rc = report(render::make_plan(photo.rgb, scene, sky, rs, ctx, plan, &timings, &cloud_resources))) return rc;
    render::Frame frame;
    if (int rc = report(render::relight(plan, rs, ctx, frame, &timings))) return rc;

    io::OutputFormat format;
    (void)io::output_format_for(o.output, format);
    io::WriteSettings ws;
    ws.command_line = command_line;
    ws.exr_type = io::ExrType::float32;
    ws.metadata = {{"input", fs::path(o.input).filename().string()},
                   {"sun_elevation_deg", std::to_string(frame.sun_elevation_deg)},
                   {"sun_azimuth_deg", std::to_string(frame.sun_azimuth_deg)},
                   {"original_sun", frame.original_sun + " elevation " + std::to_string(frame.original_elevation_deg) +
                                        " azimuth " + std::to_string(frame.original_azimuth_deg)},
                   {"sun_size", std::to_string(rs.sun.size)},
                   {"transfer", rs.transfer.enabled ? "1" : "0"},
                   {"transfer_t", std::to_string(frame.transfer_t)},
                   {"transfer_scale_deg", std::to_string(rs.transfer.scale_deg)},
                   {"transfer_shift", rs.transfer.shift},
                   {"hunt", rs.foreground.hunt ? "1" : "0"},
                   {"hunt_s", std::to_string(frame.hunt_s)},
                   {"hunt_light", rs.foreground.hunt_light},
                   {"foreground_gain", rs.foreground.gain},
                   {"foreground_normals", rs.foreground.normals},
                   {"blend_levels", std::to_string(rs.blend.levels)},
                   {"tonemap", rs.tone_map.op},
                   {"exposure_ev", std::to_string(rs.tone_map.exposure_ev)},
                   {"adaptation", std::to_string(rs.tone_map.adaptation)},
                   {"aerial_perspective", rs.aerial.enabled ? "1" : "0"},
                   {"sun_disc", rs.sun.disc ? "1" : "0"},
                   {"glare", rs.glare.enabled ? "1" : "0"},
                   {"scale", std::to_string(rs.quality.scale)},
                   {"clouds", rs.clouds.mode},
                   {"sun_transmittance", std::to_string(frame.sun_transmittance)},
                   {"key_scale", std::to_string(frame.key_scale)},
                   {"camera", "roll " + std::to_string(scene.camera.roll_deg) + " pitch " +
                                  std::to_string(scene.camera.pitch_deg) + " vfov " + std::to_string(scene.camera.vfov_deg)},
                   {"atmosphere", atmosphere::to_json(luts.settings)}};
    {
        ScopedTimer t(&timings, "Encode + write");
        const bool linear = o.hdr || format == io::OutputFormat::exr;
        if (int rc = report(io::write_image(o.output, linear ? frame.hdr : frame.image, nullptr, ws, ctx))) return rc;
    }
    if (!o.aovs.empty()) {
        ScopedTimer t(&timings, "AOVs");
        std::error_code ec;
        fs::create_directories(o.aovs, ec);
        // One task a layer (the files are independent; PIZ compression of one 3-channel
        // float image keeps about one core busy); the first failure in name order is reported.
        std::vector<std::pair<std::string, const ImageF*>> layers;
        for (const auto& [name, img] : frame.aovs)
            if (!img.empty()) layers.emplace_back((fs::path(o.aovs) / (name + ".exr")).string(), &img);
        std::vector<Status> written(layers.size(), Status::ok());
        const auto write_one = [&](std::size_t i) {
            written[i] = write_linear(layers[i].first, *layers[i].second, command_line, ctx);
        };
        if (ctx.threads() == 1) {
            // (One thread has no arena: a bare parallel_for would take every core.)
            for (std::size_t i = 0; i < layers.size(); ++i) write_one(i);
        } else {
            ctx.run([&] { tbb::parallel_for(std::size_t(0), layers.size(), write_one); });
        }
        for (const Status& st : written)
            if (int rc = report(st)) return rc;
    }
    if (!o.strip.empty()) {
        // Side-by-side strip: the photo, then the sun lowered through the sky to below the
        // horizon at the new azimuth, each frame 320 px high.
        ScopedTimer t(&timings, "Strip");
        const double elevations[] = {frame.sun_elevation_deg, 20.0, 8.0, 2.0, -3.0};
        const int fw = frame.image.width(), fh = frame.image.height();  // the frame's size (--scale)
        const int th = std::min(320, fh);
        const int tw = std::max(1, fw * th / fh);
        ImageF strip(tw * 5, th, 3);
        render::Frame f;  // one Frame: its buffers are reused from frame to frame
        for (int k = 0; k < 5; ++k) {
            render::RelightSettings ks = rs;
            ks.sun.placement = render::SunPlacement::angles;
            ks.keep_aovs = false;
            ks.sun.elevation_deg = elevations[k];
            ks.sun.azimuth_deg = frame.sun_azimuth_deg;
            if (int rc = report(render::relight(plan, ks, ctx, f))) return rc;
            if (!o.common.quiet) std::fprintf(stderr, "strip: frame %d/5 (sun at %.1f deg)\n", k + 1, elevations[k]);
            for (int y = 0; y < th; ++y)
                for (int x = 0; x < tw; ++x) {
                    const int sx = x * fw / tw, sy = y * fh / th;
                    for (int c = 0; c < 3; ++c) strip.at(k * tw + x, y, c) = f.image.at(sx, sy, c);
                }
        }
        if (int rc = report(io::write_image(o.strip, strip, nullptr, ws, ctx))) return rc;
    }
    if (!o.common.quiet)
        std::printf("wrote %s (%dx%d; sun at %.1f deg elevation, %.1f deg azimuth, from %.1f / %.1f deg (%s); "
                    "transfer t %.2f, Hunt s %.2f)\n",
                    o.output.c_str(), frame.image.width(), frame.image.height(), frame.sun_elevation_deg,
                    frame.sun_azimuth_deg, frame.original_elevation_deg, frame.original_azimuth_deg,
                    frame.original_sun.c_str(), frame.transfer_t, frame.hunt_s);
    if (!o.common.quiet && !o.original_sun.empty() && frame.original_sun == "photo")
        std::fprintf(stderr, "note: --original-sun ignored: the photo's own sun was found\n");
    if (o.timings) {
        std::printf("%s", timings.table().c_str());
        if (frame.cloud_rays > 0)
            std::printf("clouds: %lld view rays marched, %.1f density samples a ray; sun transmittance %.3f\n",
                        static_cast<long long>(frame.cloud_rays), double(frame.cloud_samples) / double(frame.cloud_rays),
                        frame.sun_transmittance);
        if (frame.shadow_triangles > 0)
            std::printf("shadows: %lld triangles in the shadow map\n", static_cast<long long>(frame.shadow_triangles));
        if (rs.lighting.flare) std::printf("flare: weight %.3f\n", frame.flare_weight);
    }
    return kExitOk;
}

}  // namespace

RunFn add_render_command(CLI::App& app, const std::string& command_line) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Relight a photo (or a scene bundle) for a new sun position");
    cmd->add_option("input", o->input, "A photo (analysed inline) or a scene bundle folder")->required();
    cmd->add_option("-o,--output", o->output, "Output: .png/.jpg/.tif tone mapped, .exr linear")->required();
    cmd->add_option("--sun-to", o->sun_to, "New sun through image point X,Y (may be outside the frame)");
    cmd->add_option("--sun-elevation", o->sun_elevation, "New sun elevation, degrees")
        ->each([o](const std::string&) { o->elevation_given = true; });
    cmd->add_option("--sun-azimuth", o->sun_azimuth, "New sun azimuth from the view direction, degrees")
        ->each([o](const std::string&) { o->azimuth_given = true; });
    cmd->add_option("--sun-delta", o->sun_delta, "Move the sun by dEl,dAz degrees");
    cmd->add_option("--original-sun", o->original_sun,
                    "The photo's sun when it has none in view: EL,AZ degrees (azimuth 0 = view "
                    "direction); default: behind the camera, at the height the sky suggests");
    add_analysis_options(*cmd, o->analysis);  // photo input only
    cmd->add_option("--sun-size", o->relight.sun.size, "Sun disc size scale")->capture_default_str();
    cmd->add_flag("--no-sun-disc", o->no_sun_disc, "Leave out the new sun's disc");
    cmd->add_flag("--no-glare", o->no_glare,
                  "Leave out the photo's glare around the moved sun (it is still taken from where it was)");
    cmd->add_option("--scale", o->scale,
                    "Frame resolution: 1 full, 0.5 (or 2) half, 0.25 (or 4) quarter (a fast preview; the output "
                    "is that size)")
        ->capture_default_str()
        ->check(CLI::IsMember({"1", "0.5", "0.25", "2", "4"}));
    cmd->add_flag("--preview", o->preview,
                  "The interactive preview: a quarter-size frame (as --scale 0.25), with the clouds' and the "
                  "lighting effects' reduced sampling");
    cmd->add_flag("--no-transfer", o->no_transfer, "No colour transfer: the rendered sky as is");
    cmd->add_option("--transfer-scale", o->relight.transfer.scale_deg,
                    "Sun move (degrees) over which the sky goes from the photo's to the rendered one")
        ->capture_default_str();
    cmd->add_option("--transfer-shift", o->relight.transfer.shift,
                    "The new render's change of mean colour and brightness: full (passed through) or "
                    "scaled (by the transfer's std ratio, as Reinhard's f alone does)")
        ->capture_default_str()
        ->check(CLI::IsMember({"full", "scaled"}));
    cmd->add_option("--blend-levels", o->relight.blend.levels,
                    "Bands of the Laplacian blend of the sky over the foreground: 1 the soft sky alpha alone "
                    "(sharp skylines), up to 4 (the paper's smooth seam; a halo as wide around thin things)")
        ->capture_default_str()
        ->check(CLI::Range(1, 4));
    cmd->add_flag("--no-hunt", o->no_hunt, "No Hunt-effect desaturation of the foreground");
    cmd->add_option("--hunt-light", o->relight.foreground.hunt_light,
                    "Light whose fall desaturates the foreground: total (sun + sky) or sun (the paper's "
                    "visible sun power: grey when the sun is hidden)")
        ->capture_default_str()
        ->check(CLI::IsMember({"total", "sun"}));
    cmd->add_option("--foreground-gain", o->relight.foreground.gain,
                    "irradiance (light on the ground) or sky (the paper's eq. 13 colour)")
        ->capture_default_str()
        ->check(CLI::IsMember({"irradiance", "sky"}));
    cmd->add_option("--foreground-normals", o->relight.foreground.normals,
                    "Surfaces the foreground's light falls on: hemisphere (spread over the upper "
                    "hemisphere) or up (a horizontal ground)")
        ->capture_default_str()
        ->check(CLI::IsMember({"hemisphere", "up"}));
    cmd->add_option("--tonemap", o->relight.tone_map.op,
                    "reinhard (2002 global), reinhard-local (dodging and burning) or none")
        ->capture_default_str()
        ->check(CLI::IsMember({"reinhard", "reinhard-local", "none"}));
    cmd->add_option("--exposure", o->relight.tone_map.exposure_ev, "Exposure change, stops")->capture_default_str();
    cmd->add_option("--adaptation", o->relight.tone_map.adaptation,
                    "Tone map re-exposure for the brightness change, 0 (none) to 1 (full)")
        ->capture_default_str();
    add_cloud_options(*cmd, o->clouds, o->relight.clouds);
    add_lighting_options(*cmd, o->lighting, o->relight.lighting);
    cmd->add_flag("--aerial-perspective", o->relight.aerial.enabled,
                  "Relight the haze between the camera and the foreground (from the depth map)");
    cmd->add_flag("--hdr", o->hdr, "Write the linear frame before tone mapping (use an .exr output)");
    cmd->add_option("--aovs", o->aovs, "Folder for every layer as linear EXR");
    cmd->add_option("--strip", o->strip, "Also write a strip of 5 sun elevations (this one, 20, 8, 2, -3)");
    cmd->add_flag("--timings", o->timings, "Print the time of each stage in ms");
    add_atmosphere_options(*cmd, o->atmosphere);
    add_common_options(*cmd, o->common);
    return [o, cmd, command_line] {
        o->analysis_given = analysis_options_given(*cmd);
        return run_render(*o, command_line);
    };
}

}  // namespace sunshift::cli
