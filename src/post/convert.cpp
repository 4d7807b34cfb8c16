// The convert pipeline: decode -> expose -> encode (include/sunshift/post/convert.h).
#include <sunshift/post/convert.h>

#include <filesystem>

#include <sunshift/io/image_io.h>
#include <sunshift/post/exposure.h>

namespace sunshift::post {

Status validate(const ConvertSettings& s) {
    SUNSHIFT_RETURN_IF_ERROR(io::validate(s.read));
    SUNSHIFT_RETURN_IF_ERROR(post::validate(s.exposure));
    SUNSHIFT_RETURN_IF_ERROR(io::validate(s.write));
    return Status::ok();
}

Status convert(const std::string& input, const std::string& output,
               const ConvertSettings& settings, const ExecContext& ctx, ConvertReport* report) {
    SUNSHIFT_RETURN_IF_ERROR(validate(settings));
    // Fail on a bad output path before spending time on the input.
    SUNSHIFT_RETURN_IF_ERROR(io::check_output_path(output));
    StageTimings local;
    StageTimings& timings = report ? report->timings : local;

    io::LoadedImage image;
    {
        ScopedTimer t(&timings, "Read + linearise");
        SUNSHIFT_RETURN_IF_ERROR(io::read_image(input, image, settings.read, ctx));
    }
    double ev = 0.0;
    {
        ScopedTimer t(&timings, "Exposure");
        ev = post::expose(image.rgb, settings.exposure, ctx);
    }
    io::WriteSettings write = settings.write;
    // The file name only: the full path, as typed, is in the recorded command line.
    write.metadata.emplace_back("input", std::filesystem::path(input).filename().string());
    write.metadata.emplace_back("exposure_ev", std::to_string(ev));
    write.metadata.emplace_back("seed", std::to_string(ctx.seed()));
    {
        ScopedTimer t(&timings, "Encode + write");
        SUNSHIFT_RETURN_IF_ERROR(io::write_image(output, image.rgb,
                                                 image.alpha.empty() ? nullptr : &image.alpha,
                                                 write, ctx));
    }
    if (report) {
        report->width = image.rgb.width();
        report->height = image.rgb.height();
        report->applied_ev = ev;
    }
    return Status::ok();
}

}  // namespace sunshift::post
