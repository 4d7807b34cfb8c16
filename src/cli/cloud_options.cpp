// Cloud options and resources (cloud_options.h).
#include "cloud_options.h"

#include <sunshift/clouds/noise.h>
#include <sunshift/io/image_io.h>

#include "args.h"

namespace sunshift::cli {

void add_cloud_options(CLI::App& cmd, CloudOptions& o, render::CloudSettings& s) {
    cmd.add_option("--clouds", s.mode,
                   "The photo's clouds: keep (relit by the volume), paper (rendered inside the cloud mask, "
                   "colour-transferred), remove, add (kept, plus rendered clouds from --cloud-mask or "
                   "--coverage), procedural (removed, rendered clouds of --coverage), off (no volume)")
        ->capture_default_str()
        ->check(CLI::IsMember({"keep", "paper", "remove", "add", "procedural", "off"}));
    cmd.add_option("--cloud-mask", o.mask_file,
                   "Painted cloud coverage for --clouds add: an image of the photo's size, white = cloud");
    cmd.add_option("--coverage", s.coverage, "Procedural cloud coverage, 0 (clear) to 1 (overcast)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd.add_option("--cloud-base", s.volume.base_m, "Cloud base above the ground, m")->capture_default_str();
    cmd.add_option("--cloud-top", s.volume.top_m, "Cloud top above the ground, m")->capture_default_str();
    cmd.add_option("--cloud-type", s.volume.type, "Cloud type: 0 stratus, 0.5 stratocumulus, 1 cumulus")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd.add_option("--cloud-density", s.volume.extinction, "Cloud extinction per metre at density 1")
        ->capture_default_str();
    cmd.add_option("--cloud-steps", s.volume.steps,
                   "View steps through the cloud layer overhead (twice as many toward the horizon)")
        ->capture_default_str()
        ->each([&s](const std::string&) { s.volume.steps_horizon = 2 * s.volume.steps; });
    cmd.add_option("--cloud-scale", s.march_scale,
                   "Cloud march resolution: one ray a pixel (1), or per 2 x 2 or 4 x 4 pixels with a "
                   "mask-aware upsample (2, 4); 0: 2 for keep (its light ratio is smooth), else 1")
        ->capture_default_str()
        ->check(CLI::IsMember({0, 1, 2, 4}));
    cmd.add_option("--wind", o.wind, "Offset of the cloud field X,Y in metres (the wind, for sequences)");
    cmd.add_option("--cloud-frame", s.frame, "Frame number of the cloud jitter (sequences)")->capture_default_str();
}

Status resolve_clouds(const CloudOptions& o, const AtmosphereOptions& atmosphere, int width, int height,
                      const ExecContext& ctx, render::CloudSettings& s, render::CloudResources& res) {
    if (!o.wind.empty()) {
        double xy[2];
        if (!parse_numbers(o.wind, 2, xy)) return Status::invalid_argument("--wind takes X,Y in metres");
        s.volume.wind_x_m = xy[0];
        s.volume.wind_y_m = xy[1];
    }
    if (!o.mask_file.empty() && s.mode != "add")
        return Status::invalid_argument("--cloud-mask goes with --clouds add");
    SUNSHIFT_RETURN_IF_ERROR(clouds::validate(s.volume));
    if (s.mode == "off") return Status::ok();
    atmosphere::AtmosphereSettings unused;
    atmosphere::CacheSettings cache;
    SUNSHIFT_RETURN_IF_ERROR(resolve_atmosphere(atmosphere, unused, cache));
    clouds::NoiseTextures t;
    SUNSHIFT_RETURN_IF_ERROR(clouds::get_noise(t, clouds::NoiseSettings{}, cache.dir, cache.read, cache.write, ctx));
    res.noise = std::make_shared<const clouds::CloudNoise>(t, ctx);
    if (!o.mask_file.empty()) {
        io::LoadedImage m;
        io::ReadSettings rs;
        SUNSHIFT_RETURN_IF_ERROR(io::read_image(o.mask_file, m, rs, ctx));
        if (m.rgb.width() != width || m.rgb.height() != height)
            return Status::bad_input(o.mask_file + ": the cloud mask is " + std::to_string(m.rgb.width()) + "x" +
                                     std::to_string(m.rgb.height()) + ", the photo " + std::to_string(width) + "x" +
                                     std::to_string(height));
        // Display values: a painted mask's white is cloud whatever its transfer curve was, so
        // the linear luminance is taken back to display-referred with the sRGB curve.
        res.mask = ImageF(width, height, 1);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const float* c = m.rgb.pixel(x, y);
                const float l = 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
                res.mask.at(x, y, 0) = l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
            }
    }
    return Status::ok();
}

}  // namespace sunshift::cli
