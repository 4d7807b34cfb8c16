// ImageInfo: what a file's header says about an image, read without decoding its pixels.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <sunshift/core/status.h>
#include <sunshift/io/settings.h>

namespace sunshift::io {

/// How the stored code values relate to light.
enum class Transfer {
    srgb,    ///< display-referred, IEC 61966-2-1 curve (default for 8/16-bit files)
    gamma,   ///< display-referred, pure power law V = L^(1/gamma) (PNG gAMA)
    linear,  ///< scene-linear (EXR, HDR, float TIFF, or metadata saying linear)
};
const char* to_string(Transfer t);

struct GpsPosition {
    double latitude_deg = 0.0;   ///< north positive
    double longitude_deg = 0.0;  ///< east positive
    std::optional<double> altitude_m;  ///< above sea level
};

struct ImageInfo {
    std::string path;
    std::string format;       ///< OpenImageIO format name: "jpeg", "png", "openexr", ...
    std::uint64_t file_bytes = 0;
    int stored_width = 0;     ///< as stored, before orientation
    int stored_height = 0;
    int width = 0;            ///< upright, after EXIF orientation
    int height = 0;
    int channels = 0;         ///< channels in the file (1 grey ... 4 RGBA, or more)
    int alpha_channel = -1;   ///< index of the alpha channel, -1 if none
    std::string pixel_type;   ///< "uint8", "uint16", "half", "float", ...
    int bits_per_sample = 0;
    std::string color_space;  ///< as the file labels it (oiio:ColorSpace), may be empty
    Transfer transfer = Transfer::srgb;  ///< how sunshift decodes it
    double gamma = 2.2;       ///< for Transfer::gamma
    int orientation = 1;      ///< EXIF orientation 1..8
    std::string datetime_original;  ///< EXIF DateTimeOriginal ("YYYY:MM:DD HH:MM:SS"), or ""
    std::string offset_time_original;  ///< its UTC offset, EXIF OffsetTimeOriginal ("+HH:MM"), or ""
    std::string camera_make;
    std::string camera_model;
    std::optional<double> focal_length_mm;  ///< EXIF FocalLength (> 0)
    /// 35 mm equivalent focal length: EXIF FocalLengthIn35mmFilm, or derived from the focal
    /// length and the sensor size (FocalPlane{X,Y}Resolution) when those are present.
    std::optional<double> focal_length_35mm;
    std::string focal_length_35mm_source;  ///< "exif", "sensor" or ""
    /// Vertical field of view of the upright image implied by focal_length_35mm, matching the
    /// 43.27 mm diagonal of a 36 x 24 mm frame to the image diagonal.
    std::optional<double> vfov_deg;
    std::optional<GpsPosition> gps;
    /// The "sunshift:KEY" string attributes of a file sunshift wrote (io::WriteSettings::
    /// metadata), by KEY: how `sequence --resume` knows a frame is its own and complete.
    std::map<std::string, std::string> sunshift;
};

/// Read the header of `path`. Fails with bad_input for a missing or unreadable file and for
/// a size that `settings` refuses.
Status read_info(const std::string& path, ImageInfo& out, const ReadSettings& settings = {});

/// The info as a JSON object (the schema of `sunshift info --json`, README).
std::string to_json(const ImageInfo& info);
/// The info as aligned human-readable lines.
std::string to_text(const ImageInfo& info);

/// Vertical field of view (degrees) of a width x height image taken with a 35 mm equivalent
/// focal length f35: the image diagonal spans the 43.27 mm diagonal of a full frame, so the
/// image height spans h = 43.27 * height / hypot(width, height) mm and vfov = 2 atan(h / 2 f35).
double vfov_from_35mm(double focal_35mm, int width, int height);

}  // namespace sunshift::io
