// Cell statistics of the analysis stage: the photo at a coarse scale, with a texture measure
// kept from the full resolution (sky extension, land band).
#pragma once

#include <algorithm>
#include <vector>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

namespace sunshift::analysis::detail {

/// Per cell of f x f pixels of `display` (RGB in [0, 1]): `texture` = the mean of
/// |dI/dx| + |dI/dy| (forward differences of the grey image at full resolution, 8-bit
/// units), then a 3 x 3 cell box; `colour` = the mean RGB. Cells at the right and bottom
/// edges are partial. A JPEG-smooth sky measures 1-3, foliage and rock 10 and more: the
/// finest scale is where land and cloud differ most (cloud interiors are smooth).
void cell_texture_colour(const ImageF& display, int f, const ExecContext& ctx, ImageF& texture, ImageF& colour);

/// Zero every run of non-zero entries of v shorter than `min_run` (a band of a skyline found
/// over a few columns only is a block, not a skyline: relit, a box in the sky).
inline void drop_short_runs(std::vector<int>& v, int min_run) {
    const int n = int(v.size());
    for (int x = 0; x < n;) {
        if (v[std::size_t(x)] == 0) { ++x; continue; }
        int end = x;
        while (end < n && v[std::size_t(end)] != 0) ++end;
        if (end - x < min_run) std::fill(v.begin() + x, v.begin() + end, 0);
        x = end;
    }
}

/// The median (upper middle) of v; 0 for an empty v.
inline double median_of(std::vector<float> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

}  // namespace sunshift::analysis::detail
