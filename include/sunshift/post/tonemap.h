// Photographic tone reproduction (Reinhard, Stark, Shirley & Ferwerda 2002), the operators the
// frame's tone-map pass applies (paper section 6.3) to linear Rec.709 images in place.
#pragma once

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

namespace sunshift::post {

/// Reinhard et al. 2002 global photographic operator with key scale `k` (scene luminance is
/// multiplied by k) and white point `white`: Ld = L (1 + L / white^2) / (1 + L), colour
/// ratios kept. white = 1 is the identity on [0, 1].
void tonemap_reinhard(ImageF& rgb, double k, double white, const ExecContext& ctx);

/// Reinhard et al. 2002 local operator (dodging and burning): per pixel the largest of 8
/// centre-surround scales over which the luminance is still uniform, Ld = L (1 + V1 / white^2)
/// / (1 + V1) with V1 the local average there (V1 = L gives the global operator).
void tonemap_reinhard_local(ImageF& rgb, double k, double white, const ExecContext& ctx);

}  // namespace sunshift::post
