// Roi: a half-open rectangle of pixels [x0, x1) x [y0, y1), as OpenImageIO's ROI.
//
// Pixel (x, y) covers the square [x, x+1) x [y, y+1); its centre is (x + 0.5, y + 0.5).
#pragma once

#include <algorithm>
#include <cstdint>

namespace sunshift {

struct Roi {
    int x0 = 0;  ///< first column
    int y0 = 0;  ///< first row
    int x1 = 0;  ///< one past the last column
    int y1 = 0;  ///< one past the last row

    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    std::int64_t npixels() const {
        return empty() ? 0 : std::int64_t(width()) * std::int64_t(height());
    }
    bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
    friend bool operator==(const Roi&, const Roi&) = default;
};

/// The rectangle [0, width) x [0, height).
inline Roi roi_of_size(int width, int height) { return Roi{0, 0, width, height}; }

/// Intersection of two rectangles (empty when they do not overlap).
inline Roi intersect(const Roi& a, const Roi& b) {
    Roi r{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
    if (r.empty()) return Roi{};
    return r;
}

}  // namespace sunshift
