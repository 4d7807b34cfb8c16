// Exposure: metering (log-average luminance) and scaling of linear images.
#pragma once

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/post/settings.h>

namespace sunshift::post {

/// Log-average ("geometric mean") luminance of Reinhard et al. 2002, eq. 1:
///     L_avg = exp( (1/N) sum_pixels log(delta + Y(x, y)) ),   delta = 1e-6,
/// over the RGB channels of `img` (>= 3 channels, linear). Negative luminance counts as 0.
/// Deterministic for any thread count and tile size (deterministic_reduce, in double).
/// With `skip_black`, pixels of exactly zero luminance (outside a fisheye circle, say) are
/// left out of the average.
double log_average_luminance(const ImageF& img, const ExecContext& ctx = {},
                             bool skip_black = false);

/// Multiply the first three channels of `img` by 2^ev, in place.
void scale_exposure(ImageF& img, double ev, const ExecContext& ctx = {});

/// Apply `settings` to `img` in place; returns the total exposure change in stops.
double expose(ImageF& img, const ExposureSettings& settings, const ExecContext& ctx = {},
              bool skip_black = false);

}  // namespace sunshift::post
