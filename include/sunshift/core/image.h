// ImageF: the one in-memory image type of sunshift (float, interleaved, owning).
//
// Every stage works on linear float pixels: the I/O layer decodes display-referred files
// (sRGB) to linear Rec.709 on read and encodes on write. Channels are interleaved (RGBRGB...)
// so that one pixel is contiguous; rows are contiguous with no padding.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <sunshift/core/allocator.h>
#include <sunshift/core/roi.h>

namespace sunshift {

class ImageF {
public:
    ImageF() = default;
    /// A width x height image of `channels` channels, every sample set to `fill`.
    ImageF(int width, int height, int channels, float fill = 0.0f);
    /// A width x height image whose samples are unspecified: for outputs that a kernel then
    /// writes in full (the pages are first touched by the kernel's threads, not zeroed here).
    static ImageF uninitialized(int width, int height, int channels);

    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    bool empty() const { return m_data.empty(); }
    Roi roi() const { return roi_of_size(m_width, m_height); }
    std::size_t size() const { return m_data.size(); }  ///< samples, width*height*channels

    float* row(int y) { return m_data.data() + std::size_t(y) * row_stride(); }
    const float* row(int y) const { return m_data.data() + std::size_t(y) * row_stride(); }
    float* pixel(int x, int y) { return row(y) + std::size_t(x) * m_channels; }
    const float* pixel(int x, int y) const { return row(y) + std::size_t(x) * m_channels; }
    float& at(int x, int y, int c) { return pixel(x, y)[c]; }
    float at(int x, int y, int c) const { return pixel(x, y)[c]; }

    std::span<float> data() { return m_data; }
    std::span<const float> data() const { return m_data; }

    friend bool operator==(const ImageF&, const ImageF&) = default;

private:
    std::size_t row_stride() const { return std::size_t(m_width) * m_channels; }

    int m_width = 0;
    int m_height = 0;
    int m_channels = 0;
    LargeFloatVector m_data;  // huge pages: whole images fault 2 MiB at a time
};

/// Apply an EXIF orientation (1..8, TIFF tag 274) so that the result is upright: 1 is the
/// identity, 2 mirrors, 3 rotates 180 degrees, 4 flips, 5 transposes, 6 rotates 90 degrees
/// clockwise, 7 transverses, 8 rotates 90 degrees counter-clockwise. Other values are taken
/// as 1. Orientations 5 to 8 swap width and height.
ImageF apply_orientation(const ImageF& src, int orientation);

}  // namespace sunshift
