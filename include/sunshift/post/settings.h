// Settings of the post-processing stage (exposure; tone mapping arrives with `render`).
#pragma once

#include <sunshift/core/status.h>

namespace sunshift::post {

struct ExposureSettings {
    /// Exposure change in stops: pixels are multiplied by 2^exposure_ev. [-30, 30]
    double exposure_ev = 0.0;
    /// Meter the image first: scale so that the log-average luminance (Reinhard et al. 2002,
    /// eq. 1) maps to `key`, then apply exposure_ev on top.
    bool auto_exposure = false;
    /// Target "key" of the auto exposure, the middle-grey value. (0, 1]
    double key = 0.18;
};

Status validate(const ExposureSettings& settings);

}  // namespace sunshift::post
