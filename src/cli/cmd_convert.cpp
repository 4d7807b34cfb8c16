// `sunshift convert IN -o OUT`: decode any image to linear light, change its exposure and
// write it in another format (EXR half/float, PNG 8/16, JPEG, TIFF 16), atomically and with
// metadata. The first pass through the library's pipeline.
#include <cstdio>
#include <memory>

#include <sunshift/post/convert.h>

#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct ConvertOptions {
    CommonOptions common;
    std::string input;
    std::string output;
    bool exr_float = false;
    bool no_dither = false;
    bool timings = false;
    post::ConvertSettings settings;
};

int run_convert(ConvertOptions& o, const std::string& command_line) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    o.settings.write.exr_type = o.exr_float ? io::ExrType::float32 : io::ExrType::half;
    o.settings.write.dither = !o.no_dither;
    o.settings.write.command_line = command_line;
    post::ConvertReport rep;
    if (int rc = report(post::convert(o.input, o.output, o.settings, ctx, &rep))) return rc;
    if (!o.common.quiet)
        std::printf("wrote %s (%dx%d, exposure %+.2f EV)\n", o.output.c_str(), rep.width,
                    rep.height, rep.applied_ev);
    if (o.timings) std::printf("%s", rep.timings.table().c_str());
    return kExitOk;
}

}  // namespace

RunFn add_convert_command(CLI::App& app, const std::string& command_line) {
    auto o = std::make_shared<ConvertOptions>();
    CLI::App* cmd = app.add_subcommand(
        "convert", "Decode an image to linear light, adjust exposure, and write it as EXR, "
                   "PNG, JPEG or TIFF");
    cmd->add_option("input", o->input, "Input image (any format OpenImageIO reads)")->required();
    cmd->add_option("-o,--output", o->output,
                    "Output file; the extension picks the format: .exr .png .jpg .tif")
        ->required();
    cmd->add_option("--exposure", o->settings.exposure.exposure_ev,
                    "Exposure change in stops (EV), applied in linear light")
        ->capture_default_str();
    cmd->add_flag("--auto-exposure", o->settings.exposure.auto_exposure,
                  "Meter the log-average luminance to --key first (Reinhard 2002)");
    cmd->add_option("--key", o->settings.exposure.key, "Middle grey of --auto-exposure")
        ->capture_default_str();
    cmd->add_flag("--float", o->exr_float, "EXR: 32-bit float samples (default: half)");
    cmd->add_option("--bits", o->settings.write.png_bits, "PNG: 8 or 16 bits per sample")
        ->capture_default_str()
        ->check(CLI::IsMember({8, 16}));
    cmd->add_option("--quality", o->settings.write.jpeg_quality, "JPEG quality 1-100")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    cmd->add_flag("--no-dither", o->no_dither, "8-bit outputs: no dither before quantising");
    cmd->add_option("--max-megapixels", o->settings.read.max_megapixels,
                    "Refuse inputs larger than this, before decoding")
        ->capture_default_str();
    cmd->add_flag("--timings", o->timings, "Print the time of each stage in ms");
    add_common_options(*cmd, o->common);
    return [o, command_line] { return run_convert(*o, command_line); };
}

}  // namespace sunshift::cli
