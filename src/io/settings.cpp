// Validation of the I/O settings.
#include <sunshift/io/settings.h>

#include <string>

namespace sunshift::io {

Status validate(const ReadSettings& s) {
    if (!(s.max_megapixels > 0.0 && s.max_megapixels <= 10000.0))
        return Status::invalid_argument("max megapixels must be in (0, 10000], got " +
                                        std::to_string(s.max_megapixels));
    if (s.min_dimension_px < 1 || s.min_dimension_px > 65536)
        return Status::invalid_argument("minimum dimension must be in [1, 65536] pixels");
    return Status::ok();
}

Status validate(const WriteSettings& s) {
    if (s.png_bits != 8 && s.png_bits != 16)
        return Status::invalid_argument("PNG bit depth must be 8 or 16, got " +
                                        std::to_string(s.png_bits));
    if (s.png_level < 0 || s.png_level > 9)
        return Status::invalid_argument("PNG compression level must be in [0, 9], got " + std::to_string(s.png_level));
    if (s.jpeg_quality < 1 || s.jpeg_quality > 100)
        return Status::invalid_argument("JPEG quality must be in [1, 100], got " +
                                        std::to_string(s.jpeg_quality));
    return Status::ok();
}

}  // namespace sunshift::io
