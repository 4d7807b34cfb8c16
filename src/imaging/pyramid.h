// Burt & Adelson pyramids (REDUCE, EXPAND, Gaussian pyramids, the collapsed Laplacian blend),
// shared by the frame's blend pass, the plan's push-pull fill and the tests.
#pragma once

#include <vector>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

namespace sunshift::imaging {

/// Pyramid depth for a w x h image: halve while the short side stays >= 8 px, at most 8.
int pyramid_levels(int w, int h);

/// Bilinear EXPAND taps along one axis: index i of a level of size n reads the coarser
/// level (size m, `factor` times coarser) at i0[i] and i1[i], weight t[i] on the second
/// (pixel centres of the coarse level sit at factor (i + 0.5) of the fine one).
struct ExpandTaps {
    std::vector<int> i0, i1;
    std::vector<float> t;
    ExpandTaps(int n, int m, int factor = 2);
};

/// Make `img` w x h x c, keeping its memory when it already has that size (contents then
/// unspecified either way).
void ensure_size(ImageF& img, int w, int h, int c);

/// Depth of the sky/foreground blend: 4 levels for frames of 512 px and more (short side),
/// fewer below (the coarsest band then is 1/8 size and the transition ~30 px wide at 1210
/// x 907). The full pyramid_levels() depth (8 there) let a sky tens of times brighter than
/// the ground leak ~250 px into it as a fog over every skyline at low suns.
int blend_levels(int w, int h);

/// REDUCE: 5-tap binomial [1 4 6 4 1] / 16 blur, then every other pixel (borders clamped).
ImageF pyramid_reduce(const ImageF& in, const ExecContext& ctx);
/// The same into `out`, with `tmp` for the horizontal pass (both reused when sized).
void pyramid_reduce(const ImageF& in, ImageF& out, ImageF& tmp, const ExecContext& ctx);

/// EXPAND to (w, h): bilinear interpolation of the coarser level (pixel centres of level l+1
/// sit at 2x + 0.5 of level l).
ImageF pyramid_expand(const ImageF& in, int w, int h, const ExecContext& ctx);

/// Gaussian pyramid: level 0 = `base` (moved in), each next level REDUCE of the previous.
std::vector<ImageF> gaussian_pyramid(ImageF base, int levels, const ExecContext& ctx);
/// The same in place: `g[0]` is the base; g is resized to `levels`, its images reused.
void gaussian_pyramid(std::vector<ImageF>& g, int levels, ImageF& tmp, const ExecContext& ctx);

/// The blend of the Laplacian bands of d (given by its Gaussian pyramid `gd`) with weights
/// `gm` (the mask's Gaussian pyramid, at least as many levels: the first gd.size() are
/// used), collapsed, plus `b` at full size (one level: out = b + m_0 d):
///     out = b + collapse(m_l (G_l(d) - EXPAND G_l+1(d))).
/// EXPAND is evaluated inline, so no level is stored twice.
ImageF collapse_blend(const std::vector<ImageF>& gd, const std::vector<ImageF>& gm, const ImageF& b,
                      const ExecContext& ctx);
/// The same with per-level work images (reused when sized); the result is work[0].
void collapse_blend(const std::vector<ImageF>& gd, const std::vector<ImageF>& gm, const ImageF& b,
                    std::vector<ImageF>& work, const ExecContext& ctx);

/// Burt & Adelson Laplacian-pyramid blend: out = a * mask + b * (1 - mask) band by band,
/// the mask's Gaussian pyramid weighting each band. Levels from the size (coarsest >= 8 px).
ImageF laplacian_blend(const ImageF& a, const ImageF& b, const ImageF& mask, const ExecContext& ctx);

/// Fill the pixels marked by `hole` (1 = unknown, fractional = partly) smoothly from their
/// surroundings by push-pull (Gortler et al. 1996); known pixels keep their values.
ImageF push_pull_fill(const ImageF& rgb, const ImageF& hole, const ExecContext& ctx);

}  // namespace sunshift::imaging
