// Sky mask: the binary mask below Shen & Wang's border, two refinements beyond the paper,
// and a soft alpha edge.
//
// Refinements (settings.refine). A Gaussian colour model (mean m, covariance S, display RGB)
// is fitted to the pixels above the border; d(p) = sqrt((p - m)^T S^-1 (p - m)) is a pixel's
// Mahalanobis distance to it.
//  - Above the border, a pixel is ground when d > not_sky_sigma AND it is darker than the
//    sky's mean luminance by more than 3 of the sky's luminance deviations (branches, wires
//    and poles in front of the sky are dark; dark cloud bases inside a bright sky are rarely
//    that far out in both tests).
//  - Below the border and above the horizon line, a pixel is sky when d < is_sky_sigma and
//    it belongs to a small connected patch of such pixels (under 0.2 % of the image: sky
//    seen through gaps in a tree line) or to a patch that touches the border from below
//    (the border stopped early on a cloud edge in that column) or comes within h/200 pixels
//    of the sky (sky seen past a cable or a branch). Other large sky-coloured
//    regions are usually hazy mountains or water and stay ground; nothing below the horizon
//    becomes sky (a lake's reflection is the sky's colour).
//  - Below the border, broad regions of clipped glare that run on from clipped sky become
//    sky (join_glare: a sun seen through branches).
// Soft alpha: the guided filter (He et al. 2010) of the binary mask with the grey image as
// guide gives a fractional edge that follows the photo's edges (no halo when blending).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include <sunshift/core/mat3.h>

#include "analysis/vegetation.h"
#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr float kClipped = 0.97f;       // a display channel at or above this is clipped
constexpr double kGlareArea = 0.01;     // a region of glare: of the image
constexpr double kGlareExtent = 0.1;    // ... and of the height in both directions

struct ColourModel {
    double mean[3] = {0, 0, 0};
    double inv[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double lum_mean = 0.0, lum_std = 0.0;
    bool valid = false;
};

ColourModel fit_model(const ImageF& display, const ImageF& mask, const ExecContext& ctx) {
    ColourModel m;
    // Per row: count, RGB sums, the 9 products, luminance sum and square (added in row order).
    constexpr int kSums = 15;
    const int h = display.height();
    std::vector<double> rows(std::size_t(h) * kSums, 0.0);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            double* r = &rows[std::size_t(y) * kSums];
            const float* p = display.row(y);
            const float* k = mask.row(y);
            for (int x = 0; x < display.width(); ++x) {
                if (k[x] < 0.5f) continue;
                const double v[3] = {p[3 * x], p[3 * x + 1], p[3 * x + 2]};
                for (int i = 0; i < 3; ++i) {
                    r[1 + i] += v[i];
                    for (int j = 0; j < 3; ++j) r[4 + 3 * i + j] += v[i] * v[j];
                }
                const double l = 0.299 * v[0] + 0.587 * v[1] + 0.114 * v[2];
                r[13] += l;
                r[14] += l * l;
                r[0] += 1;
            }
        }
    });
    double n = 0, s[3] = {0, 0, 0}, ss[9] = {0}, sl = 0, sll = 0;
    for (int y = 0; y < h; ++y) {
        const double* r = &rows[std::size_t(y) * kSums];
        n += r[0];
        for (int i = 0; i < 3; ++i) s[i] += r[1 + i];
        for (int i = 0; i < 9; ++i) ss[i] += r[4 + i];
        sl += r[13];
        sll += r[14];
    }
    if (n < 16) return m;
    double cov[9];
    for (int i = 0; i < 3; ++i) m.mean[i] = s[i] / n;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            cov[3 * i + j] = ss[3 * i + j] / n - m.mean[i] * m.mean[j] + (i == j ? 1e-6 : 0.0);
    m.valid = invert3(cov, m.inv);
    m.lum_mean = sl / n;
    m.lum_std = std::sqrt(std::max(0.0, sll / n - m.lum_mean * m.lum_mean));
    return m;
}

double mahalanobis(const ColourModel& m, const float* p) {
    const double d[3] = {p[0] - m.mean[0], p[1] - m.mean[1], p[2] - m.mean[2]};
    double q = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) q += d[i] * m.inv[3 * i + j] * d[j];
    return std::sqrt(std::max(0.0, q));
}

// Set the pixels of the kept labels (label > 0) to sky; returns how many.
std::int64_t mark_sky(const cv::Mat& labels, const std::vector<char>& keep, ImageF& mask) {
    std::int64_t marked = 0;
    for (int y = 0; y < mask.height(); ++y) {
        const int* l = labels.ptr<int>(y);
        float* m = mask.row(y);
        for (int x = 0; x < mask.width(); ++x)
            if (l[x] > 0 && keep[std::size_t(l[x])]) {
                m[x] = 1.0f;
                ++marked;
            }
    }
    return marked;
}

// Glare seen past a canopy. Clipped pixels (two channels or more at 0.97 or above) have
// no recorded colour for the model to judge: around a sun seen through branches the glare
// below the first branch is far from the sky's model and stays ground, a box of grey once
// relit. A region of ground pixels above the horizon that are clipped or sky-coloured
// (d < is_sky_sigma) joins the sky when it holds clipped pixels, is broad (1 % of the image
// or more, a tenth of the height or more in both directions) and comes within h/200 pixels
// of clipped sky that the model still places in the sky (d < not_sky_sigma): glare runs on
// from the sky into it without an edge. A white tower, a sunlit snow cap or a window's
// reflection is narrow, or stands against a sky whose colour was recorded. `sky_coloured`
// (255) holds the ground pixels already found sky-coloured where they may become sky;
// `candidate` says where a clipped one may (above the horizon, not below a barrier).
std::int64_t join_glare(const ImageF& display, const ColourModel& model, const SkySegmentSettings& s,
                        const cv::Mat& sky_coloured, const std::function<bool(int, int)>& candidate,
                        const ExecContext& ctx, ImageF& mask) {
    const int w = display.width(), h = display.height();
    const auto clipped = [&](const float* p) {
        return (p[0] >= kClipped) + (p[1] >= kClipped) + (p[2] >= kClipped) >= 2;
    };
    // grow: 255 sky-coloured candidates (given), 128 clipped ones; glare: the seeds.
    cv::Mat grow = sky_coloured.clone(), glare(h, w, CV_8U, cv::Scalar(0));
    std::vector<char> seeded(std::size_t(h), 0), grown(std::size_t(h), 0);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* m = mask.row(y);
            std::uint8_t* g = grow.ptr<std::uint8_t>(y);
            std::uint8_t* k = glare.ptr<std::uint8_t>(y);
            for (int x = 0; x < w; ++x) {
                const float* p = display.pixel(x, y);
                if (!clipped(p)) continue;
                if (m[x] > 0.5f) {
                    k[x] = mahalanobis(model, p) < s.not_sky_sigma ? 255 : 0;
                    seeded[std::size_t(y)] |= k[x] != 0;
                } else if (g[x] == 0 && candidate(x, y)) {
                    g[x] = 128;
                    grown[std::size_t(y)] = 1;
                }
            }
        }
    });
    // Nothing to do without clipped sky to run on from or clipped ground to join.
    if (std::find(seeded.begin(), seeded.end(), 1) == seeded.end() ||
        std::find(grown.begin(), grown.end(), 1) == grown.end())
        return 0;
    cv::Mat labels, st, centroids;
    const int n = cv::connectedComponentsWithStats(grow, labels, st, centroids, 8, CV_32S);
    std::vector<char> broad(std::size_t(std::max(n, 1)), 0), has_clipped(broad), keep(broad);
    for (int i = 1; i < n; ++i)
        broad[std::size_t(i)] = st.at<int>(i, cv::CC_STAT_AREA) >= kGlareArea * double(w) * h &&
                                std::min(st.at<int>(i, cv::CC_STAT_WIDTH), st.at<int>(i, cv::CC_STAT_HEIGHT)) >=
                                    kGlareExtent * h;
    const int reach = std::max(2, h / 200);
    cv::Mat near;
    cv::dilate(glare, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reach + 1, 2 * reach + 1)));
    for (int y = 0; y < h; ++y) {
        const int* l = labels.ptr<int>(y);
        const std::uint8_t* g = grow.ptr<std::uint8_t>(y);
        const std::uint8_t* nr = near.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) {
            if (l[x] == 0) continue;
            if (g[x] == 128) has_clipped[std::size_t(l[x])] = 1;
            if (nr[x]) keep[std::size_t(l[x])] = 1;
        }
    }
    for (int i = 1; i < n; ++i) keep[std::size_t(i)] = keep[std::size_t(i)] && broad[std::size_t(i)] && has_clipped[std::size_t(i)];
    return mark_sky(labels, keep, mask);
}

// Ground hanging in the sky: 8-connected ground regions that touch neither the bottom nor
// a side of the image (where a photo's ground and the trees and walls that frame it
// enter) and are smooth: dark cloud bases that the refinement's dark test or a stopped
// column cut out of the sky. Trees are never filled (green mean colour), nor thin or
// textured things held in the sky (the broken pieces of a mast or a wire: mean thickness,
// area over the longer bounding-box side, under max(3, h / 500) px; branches, a lamp: mean
// |dI/dx| + |dI/dy| over the region's interior at least kFloatingTexture 8-bit units). At
// most 5 % of the image each.
constexpr double kFloatingTexture = 6.0;

std::int64_t fill_floating_ground(const ImageF& display, const ExecContext& ctx, ImageF& mask) {
    const int w = display.width(), h = display.height();
    cv::Mat ground(h, w, CV_8U);
    for (int y = 0; y < h; ++y) {
        const float* m = mask.row(y);
        std::uint8_t* o = ground.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) o[x] = m[x] > 0.5f ? 0 : 255;
    }
    cv::Mat labels, cc, centroids;
    const int n = cv::connectedComponentsWithStats(ground, labels, cc, centroids, 8, CV_32S);
    std::vector<char> candidate(std::size_t(std::max(n, 1)), 0);
    bool any = false;
    for (int i = 1; i < n; ++i) {
        const int x0 = cc.at<int>(i, cv::CC_STAT_LEFT), y0 = cc.at<int>(i, cv::CC_STAT_TOP);
        const int x1 = x0 + cc.at<int>(i, cv::CC_STAT_WIDTH), y1 = y0 + cc.at<int>(i, cv::CC_STAT_HEIGHT);
        const int area = cc.at<int>(i, cv::CC_STAT_AREA);
        // Mean thickness across the region's long side: masts and wires are a few pixels.
        const double thickness = double(area) / std::max(x1 - x0, y1 - y0);
        const bool floating = x0 > 0 && x1 < w && y1 < h;
        candidate[std::size_t(i)] = floating && area <= 0.05 * double(w) * h && thickness >= std::max(3.0, h / 500.0);
        any = any || candidate[std::size_t(i)];
    }
    if (!any) return 0;
    // Per region, in a fixed order: texture and mean colour (sums in double).
    const ImageF grey = imaging::grey_of(display, ctx);
    // Texture over the interior only (the step into the sky at the region's edge is no
    // texture of its own): pixels whose right and lower neighbours are in the region.
    std::vector<double> texture(std::size_t(n), 0.0), inner(std::size_t(n), 0.0), rgb(3 * std::size_t(n), 0.0);
    for (int y = 0; y < h; ++y) {
        const int* l = labels.ptr<int>(y);
        const int* ln = labels.ptr<int>(std::min(h - 1, y + 1));
        const float* g = grey.row(y);
        const float* gn = grey.row(std::min(h - 1, y + 1));
        const float* p = display.row(y);
        for (int x = 0; x < w; ++x) {
            const std::size_t k = std::size_t(l[x]);
            if (!candidate[k]) continue;
            for (int c = 0; c < 3; ++c) rgb[3 * k + c] += p[3 * x + c];
            const int xn = std::min(w - 1, x + 1);
            if (l[xn] != l[x] || ln[x] != l[x]) continue;
            texture[k] += std::fabs(g[xn] - g[x]) + std::fabs(gn[x] - g[x]);
            inner[k] += 1.0;
        }
    }
    for (int i = 1; i < n; ++i) {
        if (!candidate[std::size_t(i)]) continue;
        const double a = cc.at<int>(i, cv::CC_STAT_AREA);
        const double r = rgb[3 * i] / a, g = rgb[3 * i + 1] / a, b = rgb[3 * i + 2] / a;
        const bool green = detail::is_green(r, g, b);
        const double t = inner[std::size_t(i)] > 0 ? 255.0 * texture[std::size_t(i)] / inner[std::size_t(i)] : 1e9;
        candidate[std::size_t(i)] = !green && t < kFloatingTexture;
    }
    return mark_sky(labels, candidate, mask);
}

}  // namespace

void build_sky_mask(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                    const SkySegmentSettings& s, const ExecContext& ctx, ImageF& mask,
                    ImageF& alpha, SkyStats& stats) {
    const int w = display.width(), h = display.height();
    mask = ImageF(w, h, 1, 0.0f);
    for (int y = 0; y < h; ++y) {
        float* m = mask.row(y);
        for (int x = 0; x < w; ++x) m[x] = y < border.rows[std::size_t(x)] ? 1.0f : 0.0f;
    }
    stats.threshold = border.threshold;
    stats.energy = border.energy;
    stats.refined_to_ground = stats.refined_to_sky = 0;

    const ColourModel model = s.refine ? fit_model(display, mask, ctx) : ColourModel{};
    if (model.valid) {
        // Narrow spikes of the per-column border: a cloud edge that stopped one column early,
        // or white surf/snow (blue > 128, gradients reset) that let one run deep. Against the
        // border's median over 2 % of the width, the rows in between become sky when they are
        // not clearly non-sky (spike up), or ground when they are not sky-like (spike down).
        const int half = std::max(1, w / 100);
        std::vector<int> wide(static_cast<std::size_t>(w));
        std::vector<int> window;
        for (int x = 0; x < w; ++x) {
            window.assign(border.rows.begin() + std::max(0, x - half), border.rows.begin() + std::min(w, x + half + 1));
            std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
            wide[std::size_t(x)] = window[window.size() / 2];
        }
        // Nothing below a shore line found by extend_sky_border becomes sky.
        const auto below_barrier = [&](int x, int y) {
            return !border.barrier.empty() && y >= border.barrier[std::size_t(x)];
        };
        for (int x = 0; x < w; ++x) {
            const int b = border.rows[std::size_t(x)], m = wide[std::size_t(x)];
            const int up = border.barrier.empty() ? m : std::min(m, border.barrier[std::size_t(x)]);
            for (int y = b; y < up; ++y)
                if (mahalanobis(model, display.pixel(x, y)) < s.not_sky_sigma) {
                    mask.at(x, y, 0) = 1.0f;
                    ++stats.refined_to_sky;
                }
            for (int y = std::max(m, 0); y < b; ++y)
                if (mahalanobis(model, display.pixel(x, y)) > s.is_sky_sigma) {
                    mask.at(x, y, 0) = 0.0f;
                    ++stats.refined_to_ground;
                }
        }
        const double t = horizon.theta_deg * std::numbers::pi / 180.0;
        const auto horizon_y = [&](double x) {
            return 0.5 * h + (horizon.rho_px + std::sin(t) * (x - 0.5 * w)) / std::cos(t);
        };
        // Candidates: 1 = becomes ground (above the border), 2 = may become sky (below).
        cv::Mat to_sky(h, w, CV_8U, cv::Scalar(0));
        std::vector<std::int64_t> ground_counts(std::size_t(h), 0);
        imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* p = display.row(y);
                float* m = mask.row(y);
                std::uint8_t* c = to_sky.ptr<std::uint8_t>(y);
                for (int x = 0; x < w; ++x) {
                    const float* px = p + 3 * x;
                    const double d = mahalanobis(model, px);
                    if (m[x] > 0.5f) {
                        const double l = 0.299 * px[0] + 0.587 * px[1] + 0.114 * px[2];
                        if (d > s.not_sky_sigma && l < model.lum_mean - 3.0 * model.lum_std) {
                            m[x] = 0.0f;
                            ++ground_counts[std::size_t(y)];
                        }
                    } else if (d < s.is_sky_sigma && y + 0.5 < horizon_y(x + 0.5) && !below_barrier(x, y)) {
                        c[x] = 255;
                    }
                }
            }
        });
        for (std::int64_t c : ground_counts) stats.refined_to_ground += c;
        cv::Mat labels, cc_stats, centroids;
        const int n = cv::connectedComponentsWithStats(to_sky, labels, cc_stats, centroids, 8, CV_32S);
        const double max_area = 0.002 * double(w) * h;
        std::vector<char> keep(std::size_t(std::max(n, 1)), 0);
        for (int i = 1; i < n; ++i) keep[std::size_t(i)] = cc_stats.at<int>(i, cv::CC_STAT_AREA) <= max_area;
        // Glare first: its regions hold sky-coloured pixels too, which the rules below would
        // take alone and leave the clipped rest in fragments.
        stats.refined_to_sky += join_glare(display, model, s, to_sky, [&](int x, int y) {
            return y + 0.5 < horizon_y(x + 0.5) && !below_barrier(x, y);
        }, ctx, mask);
        // Patches touching the sky just below the border (columns where a cloud edge stopped
        // the border early), or within a few pixels of the sky (sky seen past a cable or a
        // branch), join the sky whatever their size.
        for (int x = 0; x < w; ++x) {
            const int b = border.rows[std::size_t(x)];
            if (b > 0 && b < h) {
                const int l = labels.at<int>(b, x);
                if (l > 0) keep[std::size_t(l)] = 1;
            }
        }
        {
            const int reach = std::max(2, h / 200);
            cv::Mat sky8(h, w, CV_8U), near;
            for (int y = 0; y < h; ++y) {
                const float* m = mask.row(y);
                std::uint8_t* o = sky8.ptr<std::uint8_t>(y);
                for (int x = 0; x < w; ++x) o[x] = m[x] > 0.5f ? 255 : 0;
            }
            cv::dilate(sky8, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reach + 1, 2 * reach + 1)));
            for (int y = 0; y < h; ++y) {
                const int* l = labels.ptr<int>(y);
                const std::uint8_t* nr = near.ptr<std::uint8_t>(y);
                for (int x = 0; x < w; ++x)
                    if (l[x] > 0 && nr[x]) keep[std::size_t(l[x])] = 1;
            }
        }
        stats.refined_to_sky += mark_sky(labels, keep, mask);
    }

    if (s.refine) stats.refined_to_sky += fill_floating_ground(display, ctx, mask);

    double sky = 0.0;
    for (float v : mask.data()) sky += v;
    stats.sky_fraction = sky / (double(w) * h);
    stats.status = stats.sky_fraction < 0.005 ? "no_sky" : stats.sky_fraction > 0.98 ? "all_sky" : "ok";

    const int r = std::max(1, int(std::lround(s.alpha_radius * h / 1000.0)));
    const ImageF grey = imaging::grey_of(display, ctx);
    // Fast guided filter: coefficients at 1/4 resolution when the radius allows it.
    const int factor = std::clamp(r / 2, 1, 4);
    alpha = imaging::fast_guided_filter(grey, mask, r, s.alpha_epsilon, factor, ctx);
    for (float& v : alpha.data()) v = std::clamp(v, 0.0f, 1.0f);
}

}  // namespace sunshift::analysis
