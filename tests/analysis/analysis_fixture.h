// Synthetic photographs with known truth for the analysis tests.
#pragma once

#include <functional>

#include <sunshift/core/image.h>

namespace sunshift::test {

/// Display-encoded RGB in [0, 1]: a blue sky gradient above `skyline(x)` (row, pixels) and a
/// textured green-brown ground below it. Deterministic noise (counter-based).
ImageF synthetic_landscape(int width, int height, const std::function<double(double)>& skyline,
                           std::uint64_t seed = 1);

/// Per-pixel noise in [-0.5, 0.5), a counter-based hash of (seed, x, y): the same for any
/// thread count or tile size.
double pixel_noise(int x, int y, std::uint64_t seed);

/// Linear version of synthetic_landscape (sRGB decoded), as io::read_image would give.
ImageF to_linear(const ImageF& display);

}  // namespace sunshift::test
