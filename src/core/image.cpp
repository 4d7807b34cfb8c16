// ImageF storage and EXIF orientation.
#include <sunshift/core/image.h>

#include <algorithm>
#include <stdexcept>

namespace sunshift {

ImageF::ImageF(int width, int height, int channels, float fill)
    : m_width(width), m_height(height), m_channels(channels) {
    if (width < 0 || height < 0 || channels < 0)
        throw std::invalid_argument("ImageF: negative size");
    m_data.assign(std::size_t(width) * std::size_t(height) * std::size_t(channels), fill);
}

ImageF ImageF::uninitialized(int width, int height, int channels) {
    if (width < 0 || height < 0 || channels < 0)
        throw std::invalid_argument("ImageF: negative size");
    ImageF img;
    img.m_width = width;
    img.m_height = height;
    img.m_channels = channels;
    img.m_data.resize(std::size_t(width) * std::size_t(height) * std::size_t(channels));
    return img;
}

// Orientation o maps upright pixel (x, y) of the W' x H' result to stored pixel (sx, sy) of
// the W x H source. From the TIFF 6.0 definition (row 0 / column 0 placement):
//   1: (x, y)            2: (W-1-x, y)           3: (W-1-x, H-1-y)    4: (x, H-1-y)
//   5: (y, x)            6: (y, H-1-x)           7: (W-1-y, H-1-x)    8: (W-1-y, x)
// where for 5..8 the result is H x W and x runs over H, y over W.
ImageF apply_orientation(const ImageF& src, int orientation) {
    if (orientation < 2 || orientation > 8) return src;
    const int w = src.width(), h = src.height(), c = src.channels();
    const bool swap = orientation >= 5;
    ImageF dst(swap ? h : w, swap ? w : h, c);
    for (int y = 0; y < dst.height(); ++y) {
        for (int x = 0; x < dst.width(); ++x) {
            int sx = x, sy = y;
            switch (orientation) {
                case 2: sx = w - 1 - x; sy = y; break;
                case 3: sx = w - 1 - x; sy = h - 1 - y; break;
                case 4: sx = x; sy = h - 1 - y; break;
                case 5: sx = y; sy = x; break;
                case 6: sx = y; sy = h - 1 - x; break;
                case 7: sx = w - 1 - y; sy = h - 1 - x; break;
                case 8: sx = w - 1 - y; sy = x; break;
                default: break;
            }
            std::copy_n(src.pixel(sx, sy), c, dst.pixel(x, y));
        }
    }
    return dst;
}

}  // namespace sunshift
