// Broken-file makers. The PNG CRC is CRC-32/ISO-HDLC (polynomial 0xEDB88320, reflected), as
// ISO/IEC 15948 annex D specifies, over chunk type and data.
#include "bad_files.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

namespace sunshift::test {
namespace {

std::uint32_t crc32(const std::vector<std::uint8_t>& bytes) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::uint8_t b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    }
    return c ^ 0xFFFFFFFFu;
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(v >> s));
}

void chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
    put32(out, std::uint32_t(data.size()));
    std::vector<std::uint8_t> body(type, type + 4);
    body.insert(body.end(), data.begin(), data.end());
    out.insert(out.end(), body.begin(), body.end());
    put32(out, crc32(body));
}

}  // namespace

void write_truncated(const std::filesystem::path& src, const std::filesystem::path& dst,
                     double fraction) {
    std::ifstream in(src, std::ios::binary);
    const std::vector<char> all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(dst, std::ios::binary);
    out.write(all.data(), std::streamsize(double(all.size()) * fraction));
}

void write_png_header_only(const std::filesystem::path& dst, std::uint32_t width,
                           std::uint32_t height) {
    std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    std::vector<std::uint8_t> ihdr;
    put32(ihdr, width);
    put32(ihdr, height);
    ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit, RGB, deflate, adaptive, no interlace
    chunk(png, "IHDR", ihdr);
    chunk(png, "IDAT", {0x78, 0x9C, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01});  // empty zlib stream
    chunk(png, "IEND", {});
    std::ofstream out(dst, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
}

void write_ppm(const std::filesystem::path& dst, int width, int height) {
    std::ofstream out(dst, std::ios::binary);
    out << "P6\n" << width << " " << height << "\n255\n";
    out << std::string(std::size_t(width) * std::size_t(height) * 3, char(128));
}

void write_test_exr(const std::filesystem::path& dst) {
    const int w = 320, h = 240;
    // A smooth HDR gradient with a fine, deterministic ripple (nothing compresses away).
    std::vector<float> px(std::size_t(w) * h * 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &px[(std::size_t(y) * w + x) * 4];
            const float ripple = 0.05f * std::sin(0.9f * float(x) + 1.7f * float(y)) * std::cos(0.31f * float(x * y));
            p[0] = 4.0f * float(x) / w + ripple;
            p[1] = 2.0f * float(y) / h + ripple;
            p[2] = 0.5f + ripple;
            p[3] = 1.0f;
        }
    auto out = OIIO::ImageOutput::create("openexr");
    OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::HALF);
    spec.attribute("compression", "piz");
    if (!out || !out->open(dst.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, px.data()) || !out->close())
        throw std::runtime_error("write_test_exr: cannot write " + dst.string());
}

}  // namespace sunshift::test
