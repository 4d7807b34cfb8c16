// Uses only the public API (<sunshift/...>): read a photo, meter it, print what it found.
#include <cstdio>

#include <sunshift/sunshift.h>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: sunshift_consumer IMAGE\n");
        return 1;
    }
    const sunshift::ExecContext ctx(sunshift::ExecSettings{2, 64, 0});
    sunshift::io::LoadedImage image;
    const sunshift::Status s = sunshift::io::read_image(argv[1], image, {}, ctx);
    if (!s.is_ok()) {
        std::fprintf(stderr, "error: %s\n", s.message().c_str());
        return 2;
    }
    const sunshift::ImageStats stats = sunshift::image_stats(image.rgb, ctx);
    std::printf("sunshift %s: %dx%d, mean luminance %.4f, log-average %.4f\n", sunshift::kVersion,
                image.rgb.width(), image.rgb.height(), stats.mean_luminance,
                sunshift::post::log_average_luminance(image.rgb, ctx));
    return stats.pixels > 0 ? 0 : 2;
}
