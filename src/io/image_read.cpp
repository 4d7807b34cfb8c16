// Decoding any image OpenImageIO reads to linear Rec.709 float RGB (+ alpha kept aside).
//
// 8- and 16-bit samples are read natively and decoded through exact tables of the sRGB curve
// (core/color.h), or divided by the code maximum and raised to the file's gamma. Float files
// are taken as scene-linear. Grey is replicated to R = G = B.
#include <sunshift/io/image_io.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <sunshift/core/color.h>
#include <sunshift/core/parallel.h>

#include "input.h"

namespace sunshift::io {
namespace {

// Which file channels feed R, G, B and alpha.
struct ChannelMap {
    int rgb[3] = {0, 0, 0};
    int alpha = -1;
};

ChannelMap map_channels(int nchannels, int alpha_channel) {
    ChannelMap m;
    m.alpha = alpha_channel;
    std::vector<int> colour;
    for (int c = 0; c < nchannels; ++c)
        if (c != alpha_channel) colour.push_back(c);
    if (colour.empty()) colour.push_back(0);
    for (int k = 0; k < 3; ++k) m.rgb[k] = colour.size() >= 3 ? colour[std::size_t(k)] : colour[0];
    return m;
}

// Per-sample decoder from a stored code value to linear light.
template <class T>
struct Decoder {
    Transfer transfer;
    double gamma;
    const float* table;  // sRGB table for 8/16-bit, null otherwise
    float scale;         // 1 / code maximum for integer types, 1 for float

    float operator()(T v) const {
        if constexpr (std::is_integral_v<T>) {
            if (table) return table[v];
            const float x = float(v) * scale;
            return transfer == Transfer::gamma ? std::pow(x, float(gamma)) : x;
        } else {
            const float x = float(v);
            if (transfer == Transfer::srgb) return srgb_to_linear_f(x);
            if (transfer == Transfer::gamma) return x > 0.0f ? std::pow(x, float(gamma)) : x;
            return x;
        }
    }
};

template <class T>
std::int64_t decode_pixels(const std::vector<T>& raw, int width, int height, int nchannels,
                           const ChannelMap& map, const Decoder<T>& decode, ImageF& rgb,
                           ImageF* alpha, const ExecContext& ctx) {
    const TileGrid grid(roi_of_size(width, height), ctx.tile_size());
    std::vector<std::int64_t> nonfinite(std::size_t(grid.size()), 0);
    parallel_tiles(grid, ctx, [&](const Tile& t) {
        std::int64_t bad = 0;
        for (int y = t.roi.y0; y < t.roi.y1; ++y) {
            const T* src = raw.data() + (std::size_t(y) * width + t.roi.x0) * nchannels;
            float* dst = rgb.pixel(t.roi.x0, y);
            for (int x = t.roi.x0; x < t.roi.x1; ++x, src += nchannels, dst += 3) {
                for (int k = 0; k < 3; ++k) {
                    float v = decode(src[map.rgb[k]]);
                    if constexpr (!std::is_integral_v<T>) {
                        if (!std::isfinite(v)) {
                            v = 0.0f;
                            ++bad;
                        }
                    }
                    dst[k] = v;
                }
                if (alpha) {
                    float a;
                    if constexpr (std::is_integral_v<T>)
                        a = float(src[map.alpha]) * decode.scale;
                    else
                        a = float(src[map.alpha]);
                    alpha->at(x, y, 0) = std::isfinite(a) ? a : 0.0f;
                }
            }
        }
        nonfinite[std::size_t(t.index)] = bad;
    });
    std::int64_t total = 0;
    for (auto n : nonfinite) total += n;
    return total;
}

template <class T>
Status read_and_decode(OIIO::ImageInput& input, OIIO::TypeDesc type, const ImageInfo& info,
                       LoadedImage& out, const ExecContext& ctx) {
    const OIIO::ImageSpec& spec = input.spec();
    const int w = spec.width, h = spec.height, nch = spec.nchannels;
    std::vector<T> raw;
    try {
        raw.resize(std::size_t(w) * std::size_t(h) * std::size_t(nch));
    } catch (const std::bad_alloc&) {
        return Status::bad_input(info.path + ": not enough memory to decode " + std::to_string(w) +
                                 "x" + std::to_string(h) + " pixels");
    }
    if (!input.read_image(0, 0, 0, nch, type, raw.data()) || input.has_error()) {
        return Status::bad_input(info.path + ": cannot decode pixels (" +
                                 detail::one_line(input.geterror()) + ")");
    }
    Decoder<T> decode{info.transfer, info.gamma, nullptr, 1.0f};
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        decode.scale = 1.0f / 255.0f;
        if (info.transfer == Transfer::srgb) decode.table = srgb8_to_linear_table().data();
    } else if constexpr (std::is_same_v<T, std::uint16_t>) {
        decode.scale = 1.0f / 65535.0f;
        if (info.transfer == Transfer::srgb) decode.table = srgb16_to_linear_table();
    }
    const ChannelMap map = map_channels(nch, info.alpha_channel);
    out.rgb = ImageF(w, h, 3);
    out.alpha = map.alpha >= 0 ? ImageF(w, h, 1) : ImageF();
    out.nonfinite_samples = decode_pixels(raw, w, h, nch, map, decode, out.rgb,
                                          map.alpha >= 0 ? &out.alpha : nullptr, ctx);
    return Status::ok();
}

}  // namespace

Status read_image(const std::string& path, LoadedImage& out, const ReadSettings& settings,
                  const ExecContext& ctx) {
    SUNSHIFT_RETURN_IF_ERROR(validate(settings));
    out = LoadedImage{};
    std::unique_ptr<OIIO::ImageInput> input;
    SUNSHIFT_RETURN_IF_ERROR(detail::open_input(path, settings, out.info, input));

    // A truncated JPEG decodes "successfully" as grey padding; refuse it from its structure.
    if (out.info.format == "jpeg" && !detail::jpeg_stream_complete(path))
        return Status::bad_input(path + ": truncated or corrupt JPEG (the stream ends before "
                                        "its end-of-image marker)");
    if (out.info.format == "png" && !detail::png_stream_complete(path))
        return Status::bad_input(path + ": truncated or corrupt PNG (the chunks end before IEND)");

    const auto base = OIIO::TypeDesc::BASETYPE(input->spec().format.basetype);
    Status s;
    if (base == OIIO::TypeDesc::UINT8)
        s = read_and_decode<std::uint8_t>(*input, OIIO::TypeDesc::UINT8, out.info, out, ctx);
    else if (base == OIIO::TypeDesc::UINT16)
        s = read_and_decode<std::uint16_t>(*input, OIIO::TypeDesc::UINT16, out.info, out, ctx);
    else
        s = read_and_decode<float>(*input, OIIO::TypeDesc::FLOAT, out.info, out, ctx);
    input->close();
    SUNSHIFT_RETURN_IF_ERROR(s);

    if (out.nonfinite_samples > 0)
        ctx.warn(path + ": " + std::to_string(out.nonfinite_samples) +
                 " NaN/Inf samples replaced by 0");
    if (settings.apply_orientation && out.info.orientation != 1) {
        out.rgb = apply_orientation(out.rgb, out.info.orientation);
        if (!out.alpha.empty()) out.alpha = apply_orientation(out.alpha, out.info.orientation);
    }
    ctx.log(LogLevel::info, "read " + path + ": " + std::to_string(out.rgb.width()) + "x" +
                                std::to_string(out.rgb.height()) + " " + out.info.format + " " +
                                out.info.pixel_type + ", decoded as " + to_string(out.info.transfer));
    return Status::ok();
}

}  // namespace sunshift::io
