// Internal: Burt & Adelson pyramids shared by the Laplacian blend, push-pull and the frame.
#pragma once

#include <vector>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

namespace sunshift::render {

/// Pyramid depth for a w x h image: halve while the short side stays >= 8 px, at most 8.
int pyramid_levels(int w, int h);

/// REDUCE: 5-tap binomial [1 4 6 4 1] / 16 blur, then every other pixel (borders clamped).
ImageF pyramid_reduce(const ImageF& in, const ExecContext& ctx);

/// EXPAND to (w, h): bilinear interpolation of the coarser level (pixel centres of level l+1
/// sit at 2x + 0.5 of level l).
ImageF pyramid_expand(const ImageF& in, int w, int h, const ExecContext& ctx);

/// Gaussian pyramid: level 0 = `base` (moved in), each next level REDUCE of the previous.
std::vector<ImageF> gaussian_pyramid(ImageF base, int levels, const ExecContext& ctx);

/// The blend of the Laplacian bands of d (given by its Gaussian pyramid `gd`) with weights
/// `gm` (the mask's Gaussian pyramid, same levels), collapsed, plus `b` at full size:
///     out = b + collapse(m_l (G_l(d) - EXPAND G_l+1(d))).
/// EXPAND is evaluated inline, so no level is stored twice.
ImageF collapse_blend(const std::vector<ImageF>& gd, const std::vector<ImageF>& gm, const ImageF& b,
                      const ExecContext& ctx);

}  // namespace sunshift::render
