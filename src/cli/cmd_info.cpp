// `sunshift info IMAGE`: what a photograph holds (size, format, colour space, EXIF camera,
// date, GPS, focal length and field of view) and, unless --header-only, a decode of its
// pixels with simple statistics, which also proves the file is complete.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include <sunshift/core/stats.h>
#include <sunshift/io/image_io.h>

#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

struct InfoOptions {
    CommonOptions common;
    std::string path;
    bool json = false;
    bool header_only = false;
    io::ReadSettings read;
};

int run_info(const InfoOptions& o) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    io::ImageInfo info;
    ImageStats stats;
    if (o.header_only) {
        if (int rc = report(io::read_info(o.path, info, o.read))) return rc;
    } else {
        io::LoadedImage image;
        if (int rc = report(io::read_image(o.path, image, o.read, ctx))) return rc;
        info = image.info;
        stats = image_stats(image.rgb, ctx);
    }
    if (o.json) {
        auto j = nlohmann::ordered_json::parse(io::to_json(info));
        if (!o.header_only) {
            j["stats"] = {{"mean_rgb_linear", stats.mean},
                          {"max_rgb_linear", stats.max},
                          {"mean_luminance_linear", stats.mean_luminance},
                          {"clipped_fraction", stats.clipped_fraction}};
        }
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("%s", io::to_text(info).c_str());
        if (!o.header_only) {
            std::printf("%-18s%.4f %.4f %.4f (luminance %.4f)\n", "mean (linear)", stats.mean[0],
                        stats.mean[1], stats.mean[2], stats.mean_luminance);
            std::printf("%-18s%.4g %.4g %.4g\n", "max (linear)", stats.max[0], stats.max[1],
                        stats.max[2]);
            std::printf("%-18s%.2f %%\n", "clipped pixels", 100.0 * stats.clipped_fraction);
        }
    }
    return kExitOk;
}

}  // namespace

RunFn add_info_command(CLI::App& app) {
    auto o = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand(
        "info", "Describe an image: size, pixel format, colour space, EXIF camera data, GPS, "
                "field of view and pixel statistics");
    cmd->add_option("image", o->path, "Image file (any format OpenImageIO reads)")->required();
    cmd->add_flag("--json", o->json, "Print JSON instead of text (schema in README)");
    cmd->add_flag("--header-only", o->header_only,
                  "Read only the header: faster, but no statistics and no check of the pixel data");
    cmd->add_option("--max-megapixels", o->read.max_megapixels,
                    "Refuse images larger than this, before decoding")
        ->capture_default_str();
    add_common_options(*cmd, o->common);
    return [o] { return run_info(*o); };
}

}  // namespace sunshift::cli
