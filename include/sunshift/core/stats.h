// Whole-image statistics (deterministic reductions), used by `info` and later by analysis.
#pragma once

#include <array>
#include <cstdint>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

namespace sunshift {

struct ImageStats {
    std::array<double, 3> mean{};  ///< mean of R, G, B (linear)
    std::array<double, 3> min{};
    std::array<double, 3> max{};
    double mean_luminance = 0.0;     ///< Rec.709 luminance, core/color.h
    double clipped_fraction = 0.0;   ///< fraction of pixels with any channel >= 1 (saturated)
    std::int64_t pixels = 0;
};

/// Statistics of the first three channels of `img`. Bit-identical for any thread count and
/// tile size (deterministic_reduce, sums in double).
ImageStats image_stats(const ImageF& img, const ExecContext& ctx = {});

}  // namespace sunshift
