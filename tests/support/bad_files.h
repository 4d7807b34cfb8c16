// Makers of broken files for the bad-input tests.
#pragma once

#include <cstdint>
#include <filesystem>

namespace sunshift::test {

/// Copy the first `fraction` of `src` to `dst` (a file cut short, as by a failed download).
void write_truncated(const std::filesystem::path& src, const std::filesystem::path& dst,
                     double fraction);

/// A valid PNG signature and IHDR chunk claiming width x height 8-bit RGB, with a tiny
/// IDAT and IEND: a "decompression bomb" header that costs nothing to store.
void write_png_header_only(const std::filesystem::path& dst, std::uint32_t width,
                           std::uint32_t height);

/// A real scanline OpenEXR file (RGBA half, PIZ, 320 x 240, a textured image so that every
/// chunk holds data), the kind a truncation test cuts short.
void write_test_exr(const std::filesystem::path& dst);

/// A binary PPM (P6) of the given size filled with grey.
void write_ppm(const std::filesystem::path& dst, int width, int height);

}  // namespace sunshift::test
