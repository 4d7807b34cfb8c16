// Settings of the image I/O stage: what the reader accepts and how the writer encodes.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <sunshift/core/status.h>

namespace sunshift::io {

struct ReadSettings {
    /// Largest image accepted, in megapixels (10^6 pixels), checked from the file header
    /// before any pixel is decoded, so a decompression bomb is refused at once. (0, 10000]
    double max_megapixels = 200.0;
    /// Smallest accepted width and height in pixels. [1, 65536]
    int min_dimension_px = 2;
    /// Rotate/flip the pixels upright as the EXIF Orientation tag says.
    bool apply_orientation = true;
};

/// Sample type of EXR output.
enum class ExrType { half, float32 };

struct WriteSettings {
    ExrType exr_type = ExrType::half;  ///< EXR: half (default) or 32-bit float
    int png_bits = 8;                  ///< PNG: 8 or 16 bits per sample
    /// PNG zlib level [0, 9]. 3 rather than zlib's 6: about twice as fast for 4 % larger
    /// files (the dithered 2400 x 1600 example photo).
    int png_level = 3;
    /// PNG: every row with the "Sub" filter instead of libpng choosing one per row. With
    /// png_level 1 it encodes a 1210 x 807 frame in half the time of the default (70 against
    /// 150 ms, serial) for 5 % more bytes: what `sequence` uses, where encoding bounds the rate.
    bool png_fast = false;
    int jpeg_quality = 95;             ///< JPEG quality, [1, 100]
    /// Add triangular (TPDF) dither of +-1 code value before quantising to 8 bits, keyed on
    /// the pixel (rng.h), so smooth skies do not band. 16-bit and float outputs need none.
    bool dither = true;
    /// The command line that produced the image, recorded in its metadata.
    std::string command_line;
    /// More metadata, each written as attribute "sunshift:<key>" and summarised in the
    /// ImageDescription (the one text field every output format keeps).
    std::vector<std::pair<std::string, std::string>> metadata;
};

Status validate(const ReadSettings& settings);
Status validate(const WriteSettings& settings);

}  // namespace sunshift::io
