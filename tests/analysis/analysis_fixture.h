// Synthetic photographs with known truth for the analysis tests.
#pragma once

#include <functional>

#include <sunshift/core/image.h>

namespace sunshift::test {

/// Display-encoded RGB in [0, 1]: a blue sky gradient above `skyline(x)` (row, pixels) and a
/// textured green-brown ground below it. Deterministic noise (counter-based).
ImageF synthetic_landscape(int width, int height, const std::function<double(double)>& skyline,
                           std::uint64_t seed = 1);

/// Linear version of synthetic_landscape (sRGB decoded), as io::read_image would give.
ImageF to_linear(const ImageF& display);

}  // namespace sunshift::test
