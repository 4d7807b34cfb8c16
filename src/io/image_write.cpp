// Encoding and atomic writing of images (EXR, PNG, JPEG, TIFF) with sunshift metadata.
//
// Display formats are sRGB-encoded (core/color.h) and quantised to 8 or 16 bits. Before
// 8-bit quantisation a triangular-PDF dither of amplitude +-1 code value is added (the sum of
// two uniform numbers minus 1, keyed on pixel and channel, core/rng.h): it turns the banding
// of smooth skies into invisible noise and, being counter-based, is the same for any thread
// count. Pure black and pure white are left undithered.
#include <sunshift/io/image_io.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>
#include <unistd.h>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>
#include <sunshift/core/rng.h>
#include <sunshift/version.h>

#include <sunshift/io/atomic_file.h>
#include "input.h"

namespace sunshift::io {
namespace {

constexpr float kHalfMax = 65504.0f;

const char* oiio_format_name(OutputFormat f) {
    switch (f) {
        case OutputFormat::exr: return "openexr";
        case OutputFormat::png: return "png";
        case OutputFormat::jpeg: return "jpeg";
        case OutputFormat::tiff: return "tiff";
    }
    return "";
}

// Quantise linear RGB (+ alpha) to display code values of type T (uint8 or uint16).
template <class T>
std::vector<T> encode_display(const ImageF& rgb, const ImageF* alpha, bool dither,
                              const ExecContext& ctx) {
    const int w = rgb.width(), h = rgb.height(), nch = alpha ? 4 : 3;
    constexpr float kMax = float(std::numeric_limits<T>::max());
    std::vector<T> out(std::size_t(w) * h * nch);
    parallel_tiles(rgb.roi(), ctx, [&](const Tile& t) {
        for (int y = t.roi.y0; y < t.roi.y1; ++y) {
            for (int x = t.roi.x0; x < t.roi.x1; ++x) {
                const float* p = rgb.pixel(x, y);
                T* q = out.data() + (std::size_t(y) * w + x) * nch;
                Rng rng = rng_for(ctx.seed(), StageId::output_dither, x, y);
                for (int c = 0; c < nch; ++c) {
                    float v = c < 3 ? linear_to_srgb_f(p[c]) : alpha->at(x, y, 0);
                    if (!(v > 0.0f)) v = 0.0f;
                    if (v > 1.0f) v = 1.0f;
                    float code = v * kMax;
                    // Draw both numbers always, so a channel's noise does not depend on
                    // whether another channel was dithered.
                    const float u1 = rng.uniform(), u2 = rng.uniform();
                    if (dither && v > 0.0f && v < 1.0f) code += u1 + u2 - 1.0f;
                    q[c] = T(std::clamp(std::nearbyint(code), 0.0f, kMax));
                }
            }
        }
    });
    return out;
}

// Float samples for EXR; non-finite values become 0 and, for half, finite values are
// clamped to the largest half (65504) rather than overflowing to infinity.
std::vector<float> pack_float(const ImageF& rgb, const ImageF* alpha, bool half,
                              std::int64_t& clamped, std::int64_t& nonfinite) {
    const int w = rgb.width(), h = rgb.height(), nch = alpha ? 4 : 3;
    std::vector<float> out(std::size_t(w) * h * nch);
    clamped = nonfinite = 0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            float* q = out.data() + (std::size_t(y) * w + x) * nch;
            for (int c = 0; c < nch; ++c) {
                float v = c < 3 ? rgb.pixel(x, y)[c] : alpha->at(x, y, 0);
                if (!std::isfinite(v)) {
                    v = 0.0f;
                    ++nonfinite;
                } else if (half && std::abs(v) > kHalfMax) {
                    v = std::copysign(kHalfMax, v);
                    ++clamped;
                }
                q[c] = v;
            }
        }
    }
    return out;
}

std::string description(const WriteSettings& s) {
    std::string d = std::string("sunshift ") + kVersion;
    if (!s.command_line.empty()) d += "; command: " + s.command_line;
    for (const auto& [k, v] : s.metadata) d += "; " + k + "=" + v;
    return d;
}

}  // namespace

Status output_format_for(const std::string& path, OutputFormat& out) {
    const std::string ext = OIIO::Strutil::lower(std::filesystem::path(path).extension().string());
    if (ext == ".exr") out = OutputFormat::exr;
    else if (ext == ".png") out = OutputFormat::png;
    else if (ext == ".jpg" || ext == ".jpeg") out = OutputFormat::jpeg;
    else if (ext == ".tif" || ext == ".tiff") out = OutputFormat::tiff;
    else
        return Status::bad_input(
            path + ": unknown output extension '" + ext +
            "' (use .exr, .png, .jpg, .jpeg, .tif or .tiff)");
    return Status::ok();
}

Status check_output_path(const std::string& path) {
    namespace fs = std::filesystem;
    OutputFormat format;
    SUNSHIFT_RETURN_IF_ERROR(output_format_for(path, format));
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        return Status::io_error(path + ": output folder " + dir.string() + " does not exist");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        return Status::io_error(path + ": output folder " + dir.string() + " is not writable");
    if (fs::is_directory(p, ec)) return Status::io_error(path + ": is a directory");
    return Status::ok();
}

Status write_image(const std::string& path, const ImageF& rgb, const ImageF* alpha,
                   const WriteSettings& settings, const ExecContext& ctx) {
    SUNSHIFT_RETURN_IF_ERROR(validate(settings));
    SUNSHIFT_RETURN_IF_ERROR(check_output_path(path));
    OutputFormat format;
    SUNSHIFT_RETURN_IF_ERROR(output_format_for(path, format));
    if (rgb.channels() != 3 || rgb.empty())
        return Status::internal(path + ": write_image needs a non-empty 3-channel image");
    if (alpha && (alpha->width() != rgb.width() || alpha->height() != rgb.height() ||
                  alpha->channels() != 1))
        return Status::internal(path + ": alpha must be 1 channel of the image's size");
    if (format == OutputFormat::jpeg && alpha) {
        ctx.warn(path + ": JPEG has no alpha channel; alpha dropped");
        alpha = nullptr;
    }

    const int nch = alpha ? 4 : 3;
    OIIO::TypeDesc type = OIIO::TypeDesc::UINT8;
    switch (format) {
        case OutputFormat::exr:
            type = settings.exr_type == ExrType::half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
            break;
        case OutputFormat::png:
            type = settings.png_bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
            break;
        case OutputFormat::jpeg: type = OIIO::TypeDesc::UINT8; break;
        case OutputFormat::tiff: type = OIIO::TypeDesc::UINT16; break;
    }
    OIIO::ImageSpec spec(rgb.width(), rgb.height(), nch, type);
    if (alpha) spec.alpha_channel = 3;
    spec.attribute("Software", std::string("sunshift ") + kVersion);
    spec.attribute("ImageDescription", description(settings));
    spec.attribute("sunshift:version", kVersion);
    spec.attribute("sunshift:build", kBuildId);
    if (!settings.command_line.empty()) spec.attribute("sunshift:command_line", settings.command_line);
    for (const auto& [k, v] : settings.metadata) spec.attribute("sunshift:" + k, v);
    switch (format) {
        case OutputFormat::exr:
            // PIZ (lossless wavelet + Huffman) rather than zip: the example's 7 float32 AOVs
            // write in 2.9 s instead of 3.6 s and take 116 MB instead of 123 MB (2 cores).
            spec.attribute("compression", "piz");
            spec.attribute("oiio:ColorSpace", "Linear");
            break;
        case OutputFormat::png:
            spec.attribute("oiio:ColorSpace", "sRGB");
            spec.attribute("oiio:UnassociatedAlpha", 1);
            spec.attribute("png:compressionLevel", settings.png_level);
            if (settings.png_fast) spec.attribute("png:filter", 0x10);  // libpng's PNG_FILTER_SUB
            break;
        case OutputFormat::jpeg:
            spec.attribute("oiio:ColorSpace", "sRGB");
            spec.attribute("Compression", "jpeg:" + std::to_string(settings.jpeg_quality));
            break;
        case OutputFormat::tiff:
            spec.attribute("oiio:ColorSpace", "sRGB");
            spec.attribute("compression", "zip");
            spec.attribute("tiff:zipquality", 3);  // as PNG: speed over the last few percent
            spec.attribute("oiio:UnassociatedAlpha", 1);
            break;
    }

    // Encode first: a failure here leaves nothing on disk.
    std::vector<std::uint8_t> px8;
    std::vector<std::uint16_t> px16;
    std::vector<float> pxf;
    const void* pixels = nullptr;
    OIIO::TypeDesc buffer_type;
    if (format == OutputFormat::exr) {
        std::int64_t clamped = 0, nonfinite = 0;
        pxf = pack_float(rgb, alpha, settings.exr_type == ExrType::half, clamped, nonfinite);
        if (clamped) ctx.warn(path + ": " + std::to_string(clamped) +
                              " samples above 65504 clamped for half-float EXR (use float)");
        if (nonfinite) ctx.warn(path + ": " + std::to_string(nonfinite) + " NaN/Inf samples written as 0");
        pixels = pxf.data();
        buffer_type = OIIO::TypeDesc::FLOAT;
    } else if (type == OIIO::TypeDesc::UINT16) {
        px16 = encode_display<std::uint16_t>(rgb, alpha, false, ctx);
        pixels = px16.data();
        buffer_type = OIIO::TypeDesc::UINT16;
    } else {
        px8 = encode_display<std::uint8_t>(rgb, alpha, settings.dither, ctx);
        pixels = px8.data();
        buffer_type = OIIO::TypeDesc::UINT8;
    }

    AtomicFile file;
    SUNSHIFT_RETURN_IF_ERROR(file.open(path));
    auto out = OIIO::ImageOutput::create(oiio_format_name(format));
    if (!out)
        return Status::internal(path + ": no OpenImageIO writer for " + oiio_format_name(format) +
                                " (" + detail::one_line(OIIO::geterror()) + ")");
    if (!out->open(file.temp_path(), spec))
        return Status::io_error(path + ": cannot write: " + detail::one_line(out->geterror()));
    const bool ok = out->write_image(buffer_type, pixels);
    const std::string err = ok ? std::string() : out->geterror();
    const bool closed = out->close();
    if (!ok || !closed)
        return Status::io_error(path + ": write failed: " +
                                detail::one_line(err.empty() ? out->geterror() : err));
    SUNSHIFT_RETURN_IF_ERROR(file.commit());
    ctx.log(LogLevel::info, "wrote " + path + " (" + std::to_string(rgb.width()) + "x" +
                                std::to_string(rgb.height()) + ", " + type.c_str() + ")");
    return Status::ok();
}

void set_library_threads(int threads) {
    threads = std::max(1, threads);
    OIIO::attribute("threads", threads);
    OIIO::attribute("exr_threads", threads);
}

}  // namespace sunshift::io
