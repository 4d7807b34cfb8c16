// Image I/O: decode any image OpenImageIO reads to linear float RGB, and write images
// atomically.
//
// Reading: JPEG, PNG, TIFF, EXR, HDR and the rest of OpenImageIO's formats; 8/16-bit,
// half or float samples; 1 to 4 channels (grey is replicated to RGB, alpha is kept aside).
// Display-referred files are decoded to linear Rec.709 (sRGB curve, or a PNG gamma), and
// float files are taken as linear. The EXIF orientation is applied.
//
// Writing: EXR (half or float, lossless ZIP compression), PNG (8/16-bit), JPEG, TIFF (16-bit,
// ZIP); display formats are sRGB-encoded. Every write goes to a temporary file in the target
// folder which is then renamed over the target, so a killed job never leaves a truncated image.
#pragma once

#include <string>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/status.h>
#include <sunshift/io/image_info.h>
#include <sunshift/io/settings.h>

namespace sunshift::io {

struct LoadedImage {
    ImageF rgb;    ///< linear Rec.709, 3 channels, upright
    ImageF alpha;  ///< 1 channel, as stored; empty when the file has no alpha
    ImageInfo info;
    std::int64_t nonfinite_samples = 0;  ///< NaN/Inf samples found in a float file (set to 0)
};

/// Decode `path`. bad_input for a missing, unreadable, truncated, too small or too large file.
Status read_image(const std::string& path, LoadedImage& out, const ReadSettings& settings = {},
                  const ExecContext& ctx = {});

enum class OutputFormat { exr, png, jpeg, tiff };

/// The output format for a path's extension (.exr .png .jpg .jpeg .tif .tiff, any case);
/// bad_input for any other extension.
Status output_format_for(const std::string& path, OutputFormat& out);

/// Check, before any work, that `path` has a known extension and that its folder exists and
/// is writable, so a long job does not fail at its very end.
Status check_output_path(const std::string& path);

/// Write linear RGB (3 channels; `alpha`, if not null, 1 channel of the same size) to `path`
/// in the format its extension names. The write is atomic (see the file comment).
Status write_image(const std::string& path, const ImageF& rgb, const ImageF* alpha,
                   const WriteSettings& settings, const ExecContext& ctx = {});

/// Size the image libraries' own thread pools (OpenImageIO's and OpenEXR's compression;
/// both default to every core). Process-wide: for a program's entry point (the CLI calls it
/// with --threads), never for a library stage.
void set_library_threads(int threads);

}  // namespace sunshift::io
