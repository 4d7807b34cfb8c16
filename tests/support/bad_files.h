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

/// A binary PPM (P6) of the given size filled with grey.
void write_ppm(const std::filesystem::path& dst, int width, int height);

}  // namespace sunshift::test
