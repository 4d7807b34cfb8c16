// Image operations shared by the stages (analysis, the frame's plan and passes): row-parallel
// loops, box (running sums in double), Gaussian (three boxes), He et al.'s guided filter, a
// separable min filter, box downsampling and bilinear upsampling, on float images. Every
// output pixel is a pure function of the input, so results do not depend on threads.
#pragma once

#include <sunshift/core/exec.h>
#include <sunshift/core/function_ref.h>
#include <sunshift/core/image.h>

namespace sunshift::imaging {

/// Run fn(begin, end) over [0, n) in parallel chunks (rows or columns).
void parallel_ranges(int n, const ExecContext& ctx, FunctionRef<void(int, int)> fn);

/// Mean over the (2r+1)^2 window clipped to the image (each output divides by the pixels
/// it actually covers, so the borders are not darkened).
ImageF box_filter(const ImageF& src, int radius, const ExecContext& ctx);
/// The same into `out` with the scratch `tmp` (both resized as needed, their memory reused).
void box_filter(const ImageF& src, int radius, const ExecContext& ctx, ImageF& tmp, ImageF& out);

/// Gaussian of standard deviation `sigma` (pixels) by three box passes (Wells 1986: the
/// variance of n boxes of width w is n (w^2 - 1) / 12).
ImageF gaussian_blur(const ImageF& src, double sigma, const ExecContext& ctx);

/// Guided filter (He, Sun & Tang 2010): q = a I + b with a = cov(I, p) / (var(I) + eps),
/// b = mean(p) - a mean(I), a and b box-averaged. Edge-preserving where the guide has edges.
ImageF guided_filter(const ImageF& guide, const ImageF& src, int radius, double eps,
                     const ExecContext& ctx);

/// Fast guided filter (He & Sun 2015): the coefficients a, b are computed on a copy
/// subsampled by `factor` (box average), upsampled bilinearly, and applied at full
/// resolution: q = a I + b. About factor^2 times cheaper; the edge still follows the
/// full-resolution guide. factor 1 is guided_filter().
ImageF fast_guided_filter(const ImageF& guide, const ImageF& src, int radius, double eps,
                          int factor, const ExecContext& ctx);

/// Box-average downsampling by an integer factor (partial blocks at the edges averaged
/// over what they hold), and bilinear upsampling to a given size (pixel-centre aligned).
ImageF downsample(const ImageF& src, int factor, const ExecContext& ctx);
ImageF upsample(const ImageF& src, int width, int height, const ExecContext& ctx);

/// Minimum over the (2r+1)^2 window (erosion), separable.
ImageF min_filter(const ImageF& src, int radius, const ExecContext& ctx);

/// Luminance-like grey (0.299 R + 0.587 G + 0.114 B, as Shen & Wang on display values).
ImageF grey_of(const ImageF& rgb, const ExecContext& ctx);

}  // namespace sunshift::imaging
