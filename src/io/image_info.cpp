// Header reading (ImageInfo) and the checks made before any pixel is decoded.
#include <sunshift/io/image_info.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>
#include <OpenImageIO/strutil.h>

#include "input.h"

namespace sunshift::io {

const char* to_string(Transfer t) {
    switch (t) {
        case Transfer::srgb: return "sRGB";
        case Transfer::gamma: return "gamma";
        case Transfer::linear: return "linear";
    }
    return "?";
}

double vfov_from_35mm(double focal_35mm, int width, int height) {
    const double diagonal_mm = std::hypot(36.0, 24.0);  // 43.27 mm
    const double h_mm = diagonal_mm * height / std::hypot(double(width), double(height));
    return 2.0 * std::atan(h_mm / (2.0 * focal_35mm)) * 180.0 / std::numbers::pi;
}

namespace detail {

std::string one_line(const std::string& text) {
    std::string first;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        line = std::string(OIIO::Strutil::strip(line));
        if (line.empty()) continue;
        if (first.empty())
            first = line;
        else if (line != first && first.size() + line.size() < 300)
            first += "; " + line;
    }
    return first.empty() ? std::string("unknown error") : first;
}

namespace {

std::string trimmed_attribute(const OIIO::ImageSpec& spec, const char* name) {
    return std::string(OIIO::Strutil::strip(spec.get_string_attribute(name)));
}

// EXIF stores a GPS coordinate as degrees, minutes, seconds (three rationals) plus a
// hemisphere letter.
std::optional<double> gps_coordinate(const OIIO::ImageSpec& spec, const char* name,
                                     const char* ref_name, char negative_ref) {
    const OIIO::ParamValue* p = spec.find_attribute(name);
    if (!p || p->nvalues() * int(p->type().basevalues()) < 3) return std::nullopt;
    const double d = p->get_float_indexed(0), m = p->get_float_indexed(1),
                 s = p->get_float_indexed(2);
    double value = d + m / 60.0 + s / 3600.0;
    const std::string ref = spec.get_string_attribute(ref_name);
    if (!ref.empty() && (ref[0] == negative_ref || ref[0] == negative_ref + 32)) value = -value;
    return value;
}

// Millimetres per EXIF FocalPlaneResolutionUnit: 2 inch, 3 cm; 4 mm and 5 um are used by
// some cameras though not in the standard.
std::optional<double> resolution_unit_mm(int unit) {
    switch (unit) {
        case 2: return 25.4;
        case 3: return 10.0;
        case 4: return 1.0;
        case 5: return 0.001;
        default: return std::nullopt;
    }
}

void fill_camera(const OIIO::ImageSpec& spec, ImageInfo& info) {
    // EXIF 2.31's OffsetTime* tags give the UTC offset of the matching date/time tag.
    info.datetime_original = trimmed_attribute(spec, "Exif:DateTimeOriginal");
    info.offset_time_original = trimmed_attribute(spec, "Exif:OffsetTimeOriginal");
    if (info.datetime_original.empty()) {
        info.datetime_original = trimmed_attribute(spec, "DateTime");
        info.offset_time_original = trimmed_attribute(spec, "Exif:OffsetTime");
    }
    info.camera_make = trimmed_attribute(spec, "Make");
    info.camera_model = trimmed_attribute(spec, "Model");

    const float f = spec.get_float_attribute("Exif:FocalLength", 0.0f);
    if (f > 0.0f && std::isfinite(f)) info.focal_length_mm = f;
    const int f35 = spec.get_int_attribute("Exif:FocalLengthIn35mmFilm", 0);
    if (f35 > 0) {
        info.focal_length_35mm = f35;
        info.focal_length_35mm_source = "exif";
    } else if (info.focal_length_mm) {
        // Sensor size from the focal-plane resolution (pixels per unit) of the camera's own
        // pixel grid, PixelX/YDimension (the file may have been resized since).
        const float xres = spec.get_float_attribute("Exif:FocalPlaneXResolution", 0.0f);
        const float yres = spec.get_float_attribute("Exif:FocalPlaneYResolution", 0.0f);
        const int px = spec.get_int_attribute("Exif:PixelXDimension", 0);
        const int py = spec.get_int_attribute("Exif:PixelYDimension", 0);
        const auto unit = resolution_unit_mm(spec.get_int_attribute("Exif:FocalPlaneResolutionUnit", 2));
        if (xres > 0 && yres > 0 && px > 0 && py > 0 && unit) {
            const double w_mm = px / double(xres) * *unit, h_mm = py / double(yres) * *unit;
            const double crop = std::hypot(36.0, 24.0) / std::hypot(w_mm, h_mm);
            if (crop > 0.1 && crop < 20.0) {
                info.focal_length_35mm = *info.focal_length_mm * crop;
                info.focal_length_35mm_source = "sensor";
            }
        }
    }
    if (info.focal_length_35mm)
        info.vfov_deg = vfov_from_35mm(*info.focal_length_35mm, info.width, info.height);

    const auto lat = gps_coordinate(spec, "GPS:Latitude", "GPS:LatitudeRef", 'S');
    const auto lon = gps_coordinate(spec, "GPS:Longitude", "GPS:LongitudeRef", 'W');
    if (lat && lon) {
        GpsPosition gps{*lat, *lon, std::nullopt};
        if (const OIIO::ParamValue* a = spec.find_attribute("GPS:Altitude")) {
            double alt = a->get_float();
            if (spec.get_int_attribute("GPS:AltitudeRef", 0) == 1) alt = -alt;
            gps.altitude_m = alt;
        }
        info.gps = gps;
    }
}

Transfer decide_transfer(const OIIO::ImageSpec& spec, double& gamma) {
    const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    const auto base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
    const bool is_float = base == OIIO::TypeDesc::HALF || base == OIIO::TypeDesc::FLOAT ||
                          base == OIIO::TypeDesc::DOUBLE;
    using OIIO::Strutil::iequals;
    if (is_float) return iequals(cs, "sRGB") ? Transfer::srgb : Transfer::linear;
    if (iequals(cs, "linear") || iequals(cs, "scene_linear") || iequals(cs, "lin_srgb") ||
        iequals(cs, "lin_rec709"))
        return Transfer::linear;
    if (OIIO::Strutil::istarts_with(cs, "gamma")) {
        const float g = spec.get_float_attribute("oiio:Gamma", 0.0f);
        gamma = g > 0.0f ? g : OIIO::Strutil::stof(cs.substr(5));
        if (!(gamma > 0.1 && gamma < 10.0)) gamma = 2.2;
        return std::abs(gamma - 1.0) < 1e-3 ? Transfer::linear : Transfer::gamma;
    }
    return Transfer::srgb;
}

}  // namespace

Status open_input(const std::string& path, const ReadSettings& settings, ImageInfo& info,
                  std::unique_ptr<OIIO::ImageInput>& input) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) return Status::bad_input(path + ": no such file");
    if (fs::is_directory(st)) return Status::bad_input(path + ": is a directory, not an image");
    const auto bytes = fs::file_size(path, ec);
    if (ec) return Status::bad_input(path + ": cannot read file size: " + ec.message());
    if (bytes == 0) return Status::bad_input(path + ": empty file, not an image");

    // Keep unassociated (straight) alpha as stored: colour is decoded before any
    // premultiplication could mix it with alpha.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    input = OIIO::ImageInput::open(path, &config);
    if (!input) {
        const std::string err = OIIO::geterror();
        return Status::bad_input(path + ": not a readable image (" + one_line(err) + ")");
    }
    const OIIO::ImageSpec& spec = input->spec();
    info = ImageInfo{};
    info.path = path;
    info.format = input->format_name();
    info.file_bytes = bytes;
    info.stored_width = spec.width;
    info.stored_height = spec.height;
    info.channels = spec.nchannels;
    info.alpha_channel = spec.alpha_channel;
    if (info.alpha_channel < 0 && spec.nchannels == 2) info.alpha_channel = 1;  // grey + alpha
    info.pixel_type = spec.format.c_str();
    info.bits_per_sample = spec.get_int_attribute("oiio:BitsPerSample", int(spec.format.size() * 8));
    info.color_space = spec.get_string_attribute("oiio:ColorSpace");
    info.transfer = decide_transfer(spec, info.gamma);
    for (const OIIO::ParamValue& a : spec.extra_attribs) {
        const std::string name = a.name().string();
        if (name.rfind("sunshift:", 0) == 0 && a.type() == OIIO::TypeDesc::STRING)
            info.sunshift[name.substr(9)] = a.get_string();
    }
    info.orientation = spec.get_int_attribute("Orientation", 1);
    if (info.orientation < 1 || info.orientation > 8) info.orientation = 1;
    const bool swap = settings.apply_orientation && info.orientation >= 5;
    info.width = swap ? spec.height : spec.width;
    info.height = swap ? spec.width : spec.height;

    // Checks on the header alone, before decoding.
    if (spec.deep) return Status::bad_input(path + ": deep images are not supported");
    if (spec.width <= 0 || spec.height <= 0 || spec.depth > 1)
        return Status::bad_input(path + ": image has zero size (" + std::to_string(spec.width) +
                                 "x" + std::to_string(spec.height) + ")");
    if (spec.nchannels < 1) return Status::bad_input(path + ": image has no channels");
    const double megapixels = double(spec.width) * double(spec.height) / 1e6;
    if (megapixels > settings.max_megapixels) {
        char msg[256];
        std::snprintf(msg, sizeof msg,
                      ": image is %dx%d (%.1f megapixels), over the limit of %g megapixels "
                      "(raise it with --max-megapixels)",
                      spec.width, spec.height, megapixels, settings.max_megapixels);
        return Status::bad_input(path + msg);
    }
    if (spec.width < settings.min_dimension_px || spec.height < settings.min_dimension_px)
        return Status::bad_input(path + ": image is " + std::to_string(spec.width) + "x" +
                                 std::to_string(spec.height) + ", smaller than the minimum " +
                                 std::to_string(settings.min_dimension_px) + "x" +
                                 std::to_string(settings.min_dimension_px) + " pixels");
    fill_camera(spec, info);
    return Status::ok();
}

}  // namespace detail

Status read_info(const std::string& path, ImageInfo& out, const ReadSettings& settings) {
    SUNSHIFT_RETURN_IF_ERROR(validate(settings));
    std::unique_ptr<OIIO::ImageInput> input;
    Status s = detail::open_input(path, settings, out, input);
    if (input) input->close();
    return s;
}

std::string to_json(const ImageInfo& info) {
    nlohmann::ordered_json j;
    j["path"] = info.path;
    j["format"] = info.format;
    j["file_bytes"] = info.file_bytes;
    j["width"] = info.width;
    j["height"] = info.height;
    j["stored_width"] = info.stored_width;
    j["stored_height"] = info.stored_height;
    j["channels"] = info.channels;
    j["alpha_channel"] = info.alpha_channel;
    j["pixel_type"] = info.pixel_type;
    j["bits_per_sample"] = info.bits_per_sample;
    j["color_space"] = info.color_space;
    j["transfer"] = to_string(info.transfer);
    if (info.transfer == Transfer::gamma) j["gamma"] = info.gamma;
    j["orientation"] = info.orientation;
    j["datetime_original"] = info.datetime_original.empty() ? nlohmann::ordered_json(nullptr)
                                                            : nlohmann::ordered_json(info.datetime_original);
    j["offset_time_original"] = info.offset_time_original.empty() ? nlohmann::ordered_json(nullptr)
                                                                  : nlohmann::ordered_json(info.offset_time_original);
    j["camera_make"] = info.camera_make;
    j["camera_model"] = info.camera_model;
    auto opt = [](const std::optional<double>& v) {
        return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    j["focal_length_mm"] = opt(info.focal_length_mm);
    j["focal_length_35mm"] = opt(info.focal_length_35mm);
    j["focal_length_35mm_source"] = info.focal_length_35mm_source;
    j["vfov_deg"] = opt(info.vfov_deg);
    if (info.gps) {
        j["gps"] = {{"latitude_deg", info.gps->latitude_deg},
                    {"longitude_deg", info.gps->longitude_deg},
                    {"altitude_m", opt(info.gps->altitude_m)}};
    } else {
        j["gps"] = nullptr;
    }
    return j.dump(2);
}

namespace {
const char* orientation_name(int o) {
    static const char* names[] = {"",
                                  "normal",
                                  "mirrored horizontally",
                                  "rotated 180",
                                  "mirrored vertically",
                                  "transposed",
                                  "rotated 90 clockwise",
                                  "transversed",
                                  "rotated 90 counter-clockwise"};
    return (o >= 1 && o <= 8) ? names[o] : "?";
}
}  // namespace

std::string to_text(const ImageInfo& info) {
    std::ostringstream o;
    auto row = [&](const char* key, const std::string& value) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%-18s", key);
        o << buf << value << "\n";
    };
    auto num = [](double v, const char* fmt) {
        char buf[64];
        std::snprintf(buf, sizeof buf, fmt, v);
        return std::string(buf);
    };
    row("file", info.path);
    row("format", info.format + ", " + std::to_string(info.file_bytes) + " bytes");
    std::string size = std::to_string(info.width) + " x " + std::to_string(info.height);
    if (info.width != info.stored_width)
        size += " (stored " + std::to_string(info.stored_width) + " x " +
                std::to_string(info.stored_height) + ")";
    row("size", size);
    std::string ch = std::to_string(info.channels);
    ch += info.alpha_channel >= 0 ? " (alpha: channel " + std::to_string(info.alpha_channel) + ")"
                                  : " (no alpha)";
    row("channels", ch);
    row("pixel format", info.pixel_type + ", " + std::to_string(info.bits_per_sample) + " bits");
    std::string cs = info.color_space.empty() ? "(unlabelled)" : info.color_space;
    cs += std::string(", decoded as ") + to_string(info.transfer);
    if (info.transfer == Transfer::gamma) cs += num(info.gamma, " %.2f");
    row("colour space", cs);
    row("orientation", std::to_string(info.orientation) + " (" + orientation_name(info.orientation) + ")");
    row("date/time", info.datetime_original.empty() ? "-"
                     : info.datetime_original + (info.offset_time_original.empty() ? " (no zone)"
                                                                                    : " " + info.offset_time_original));
    // Many cameras repeat the make in the model ("Canon" / "Canon EOS 400D").
    const bool repeats = !info.camera_make.empty() &&
                         info.camera_model.rfind(info.camera_make, 0) == 0;
    const std::string camera = repeats ? info.camera_model
                                       : info.camera_make + (info.camera_make.empty() ? "" : " ") +
                                             info.camera_model;
    row("camera", camera.empty() ? "-" : camera);
    row("focal length", info.focal_length_mm ? num(*info.focal_length_mm, "%.1f mm") : "-");
    row("35mm equivalent", info.focal_length_35mm
                               ? num(*info.focal_length_35mm, "%.1f mm") + " (" +
                                     info.focal_length_35mm_source + ")"
                               : "-");
    row("vertical FOV", info.vfov_deg ? num(*info.vfov_deg, "%.1f deg") : "- (default 80 deg)");
    if (info.gps) {
        std::string g = num(info.gps->latitude_deg, "%.6f") + ", " + num(info.gps->longitude_deg, "%.6f");
        if (info.gps->altitude_m) g += num(*info.gps->altitude_m, ", %.1f m");
        row("GPS", g);
    } else {
        row("GPS", "-");
    }
    return o.str();
}

}  // namespace sunshift::io
