// The sun in the photo: flood fill from a click, or automatic detection.
//
// Brightness is display luminance Y' = 0.299 R' + 0.587 G' + 0.114 B' of the sRGB-encoded
// values in [0, 1] (what the eye and the camera's clipping see).
//
// Click: the brightest pixel within search_radius (fraction of the diagonal) of the click is
// the seed; it must reach min_seed_luminance. The fill keeps 8-connected pixels with
// Y' >= fill_fraction * Y'(seed), within a disc of 10 % of the diagonal around the seed
// (a clipped sun inside a clipped white cloud would otherwise take the cloud). JPEG ringing
// leaves pinholes and a ragged rim: a 2-pixel morphological closing and a hole fill repair
// them. Centroid, area, radius sqrt(area / pi) and the clipped fraction (pixels with a
// channel at clip_level) follow from the mask.
//
// Automatic: connected components of near-saturated sky pixels (Y' >= 0.95) are scored by
// roundness (bounding-box aspect), fill (area over the inscribed ellipse of the box) and
// size (a sun or its glare covers 0.001 % to 3 % of the frame; large white clouds do not
// stay round and filled), halved for blobs touching the frame. Candidates at or above
// min_confidence are tried best first (at most five): a candidate's brightest pixel seeds
// the same fill as a click, and the first that passes the glow, smoothness and core colour tests below is the sun (a
// runner-up must also fill a round region of some size).
//
// Glow test (automatic only). A clipped blob is as often a glint (the sun's reflection on a
// wall, on wet sand, a lit cloud top, a city light at dusk) as the sun, and size, shape and
// brightness do not tell them apart. A real sun, even behind cloud, lights the sky around it:
// its glare falls off with the distance in every direction the sky is seen. With R the
// filled region's radius (at least 1 % of the diagonal), in 32 directions the mean display
// luminance of sky samples at 1.5 k R and 3 k R (each a 5 x 5 grid over 0.6 k R) is compared
// for k = 1 and 2: the direction falls off when the nearer is brighter by more than 0.02,
// rises in the opposite case. A scale's score is (falls - rises) / tested directions; the
// falloff is the lower of the scales that have at least 8 tested directions. A candidate
// whose nearer scale has fewer than 8 (its fill covers the sky there, or the frame cuts it
// off) shows no glow and scores 0. Below min_falloff there is no sun. On the shared photos
// the 10 real suns found score 0.18-1 (the lowest: a sun hidden behind cloud with rays) with
// 10-32 directions tested at k = 1; the five rejected glints score -0.56-0.0, and the three
// untestable candidates (2-6 directions) were all bright haze or a lit cloud, none the sun.
//
// Smoothness test (automatic only). A glow falls smoothly; a lit cloud top's brightness ends
// at the cloud's edge, in one step. Along 32 rays from 1.2 R to 4 R over sky, of the rays
// whose luminance drops (by 0.03 or more), the fraction where no single step takes 35 % of
// the drop must reach min_smoothness (0.15), when 8 or more rays can be tested. On the
// shared photos the real suns score 0.20-1 (or cannot be tested); two lit cumulus tops score
// 0.05 and 0.11 and are rejected; a third and a UAV's bright haze (0.50-0.52) are not.
//
// Core colour test (automatic only). The sun is some 10^5 times brighter than the sky
// around it, and its light is white to red (Rayleigh extinction takes the blue out first):
// wherever its disc is seen, even through a cloud that leaves the disc visible, it
// saturates the sensor, and the red channel saturates with or before the others. A bright
// region whose red channel stays below clip_level everywhere is not the sun: the brightest
// part of a white cumulus lit by the blue sky (blue clipped, red at 0.95: the shared rocky
// mountain's false sun), or of an overcast's haze (no channel clipped). On the shared
// photos all 11 real suns have red-clipped pixels in their fill (1 of 4 to 50 000); the
// rejected: that cumulus and 6 of the 19 false suns of the UAV ground truth's overcast
// frames. A linear HDR photo's sun, above 1, clips in the display encoding. (A sunset disc
// exposed below clipping would be missed; it is rare in JPEGs, and a click finds it.)
//
// Aureole test (automatic only), on the located sun (below). Aerosols scatter the sun's light
// forward into a bright aureole that falls off over tens of degrees, and that light is the
// sun's: white to warm, against the sky's blue or the haze's own colour. So around the sun
// the sky is both brighter and warmer ((R - B) / (R + B)) than farther out. With R the
// located fill's radius, the sky's mean luminance must fall by min_aureole_drop (0.10) from
// the ring at 1.5 R to the ring at 4 R and its warmth by min_aureole_warming (0.01). A
// brighter patch of haze or an over-exposed corner keeps the haze's colour; its glow is the
// haze's, not the sun's. The exception is the sun's disc itself: a white core (all three
// channels clipped) of min_white_core (20 %) of the fill or more, round (axis ratio 0.5)
// and clear of the frame, is the sun whatever lies around it (an over-exposed clear sky, in
// which the aureole has nothing left to brighten). On the shared photos the ten real suns
// measure drops of 0.11-0.30 and warmings of 0.020-0.13, except the over-exposed midday
// sun (0.06, -0.003), taken by its white core (32 %, axis ratio 0.67); the 13 bright
// patches of haze and lit cloud the UAV frames passed the earlier tests with (2 of them the
// shared tilted-horizon photos) measure 0.03-0.16 and -0.02-0.05, none both, and none has
// a round white core clear of the frame. The figures hold at 1024 px wide. A lit cumulus
// top with blue sky around it is bright and warm against the blue and passes: at 640 px
// and below, palm island's (drop 0.26, warming 0.10) is taken, as the golden relit_small
// shows.
//
// Where the sun is (automatic only). The fill's centroid is the sun only when the fill is
// its disc: in an over-exposed sky the fill (96 % of a clipped peak) is a plateau of glare,
// haze and lit cloud that its seed, the first clipped pixel in scan order, leaves far from
// the sun (the shared photos' fills were 0.09-0.31 of the width off the suns their sources
// give). The glare is brightest where the sun is, so the sun is sought as the maximum of the
// sky's luminance blurred at 1 % of the diagonal (sky only; the ground counts as dark,
// so the maximum does not sit on a ridge), climbing from the fill's own blurred maximum
// through pixels at 95 % of it or more, within 10 % of the diagonal of it (a brighter
// cloud farther off is not the sun's). The blur runs on a box-averaged copy of at most
// 512 pixels a side (1/4 - 1/8 of a 12 MP photo; the position is that copy's pixel, at
// most 0.2 % of the diagonal off). The accepted candidate is then filled again from the
// brightest photo pixel in that copy's pixel, and the sun put at the maximum. On the shared
// photos' ten suns the distance to the position their sources give fell from a median of
// 0.135 to 0.033 of the frame (mean 0.144 to 0.057); two stay far off: a sun just outside
// the top edge (0.18: its glare's peak inside the frame is taken) and a glare behind trees
// on the frozen lake (0.14).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "analysis/sun_fill.h"

namespace sunshift::analysis {
namespace {

inline float luma(const float* p) { return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]; }

// Also counts, in *red_clipped, the fill's pixels whose red channel is at the clip level
// (the core colour test of the file comment).
void fill_from_seed(const ImageF& display, int sx, int sy, const SunSettings& s,
                    SunObservation& obs, ImageF& sun_mask, std::int64_t* red_clipped = nullptr) {
    const int w = display.width(), h = display.height();
    const float peak = luma(display.pixel(sx, sy));
    const float level = float(s.fill_fraction) * peak;
    const double max_r = 0.1 * std::hypot(double(w), double(h));
    cv::Rect box;
    const cv::Mat m = fill_region(w, h, sx, sy, max_r,
                                  [&](int x, int y) { return luma(display.pixel(x, y)) >= level; }, box);

    sun_mask = ImageF(w, h, 1, 0.0f);
    double sx_sum = 0, sy_sum = 0;
    std::int64_t area = 0, clipped = 0, red = 0;
    float brightest = 0.0f;
    for (int y = box.y; y < box.y + box.height; ++y)
        for (int x = box.x; x < box.x + box.width; ++x) {
            if (!m.at<std::uint8_t>(y, x)) continue;
            sun_mask.at(x, y, 0) = 1.0f;
            sx_sum += x + 0.5;
            sy_sum += y + 0.5;
            ++area;
            const float* p = display.pixel(x, y);
            if (std::max({p[0], p[1], p[2]}) >= float(s.clip_level)) ++clipped;
            if (p[0] >= float(s.clip_level)) ++red;
            brightest = std::max(brightest, luma(p));
        }
    obs.present = true;
    obs.area_px = area;
    obs.x = sx_sum / double(area);
    obs.y = sy_sum / double(area);
    obs.radius_px = std::sqrt(double(area) / std::numbers::pi);
    obs.clipped_fraction = double(clipped) / double(area);
    obs.clipped = obs.clipped_fraction > 0.5;
    obs.peak_luminance = brightest;
    if (red_clipped) *red_clipped = red;
}

// The glow test of the file comment: the lower of the two scales' scores, or 0 when the
// nearer scale has too little sky to test.
double glow_falloff(const ImageF& display, const ImageF& sky_mask, bool use_mask, double cx, double cy,
                    double radius) {
    const int w = display.width(), h = display.height();
    const double r = std::max(radius, 0.01 * std::hypot(double(w), double(h)));
    // Mean luminance of the sky samples of a 5 x 5 grid of spacing `step` around (x, y);
    // false when fewer than half of them are sky inside the frame.
    const auto patch = [&](double x, double y, double step, double& mean) {
        double sum = 0.0;
        int n = 0;
        for (int j = -2; j <= 2; ++j)
            for (int i = -2; i <= 2; ++i) {
                const int px = int(std::floor(x + step * i)), py = int(std::floor(y + step * j));
                if (px < 0 || py < 0 || px >= w || py >= h) continue;
                if (use_mask && sky_mask.at(px, py, 0) <= 0.5f) continue;
                sum += luma(display.pixel(px, py));
                ++n;
            }
        if (2 * n < 25) return false;
        mean = sum / n;
        return true;
    };
    constexpr int kMinTested = 8;
    double falloff = 1.0;
    for (double k : {1.0, 2.0}) {
        int tested = 0, falls = 0, rises = 0;
        for (int a = 0; a < 32; ++a) {
            const double angle = 2.0 * std::numbers::pi * (a + 0.5) / 32.0;
            const double c = std::cos(angle), sn = std::sin(angle);
            double near = 0.0, far = 0.0;
            if (!patch(cx + 1.5 * k * r * c, cy + 1.5 * k * r * sn, 0.15 * k * r, near) ||
                !patch(cx + 3.0 * k * r * c, cy + 3.0 * k * r * sn, 0.15 * k * r, far))
                continue;
            ++tested;
            falls += near - far > 0.02;
            rises += far - near > 0.02;
        }
        if (tested < kMinTested) {
            if (k == 1.0) return 0.0;  // no sky to see a glow in
            continue;
        }
        falloff = std::min(falloff, double(falls - rises) / tested);
    }
    return falloff;
}

// Second moments of a set of pixel positions, summed; axis_ratio() is the ratio of the
// smaller to the larger eigenvalue of their covariance (1 for a disc, 0 for a line; 0 for
// fewer than 2 points).
struct Moments2 {
    double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    void add(int x, int y) {
        n += 1; sx += x; sy += y;
        sxx += double(x) * x; syy += double(y) * y; sxy += double(x) * y;
    }
    double axis_ratio() const {
        if (n < 2) return 0.0;
        const double cxx = sxx / n - (sx / n) * (sx / n), cyy = syy / n - (sy / n) * (sy / n);
        const double cxy = sxy / n - (sx / n) * (sy / n);
        const double tr = 0.5 * (cxx + cyy), d = std::sqrt(std::max(0.0, 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
        return tr + d > 0 ? (tr - d) / (tr + d) : 0.0;
    }
};

// The axis ratio of the mask's pixel positions over the box [x0, x1) x [y0, y1) that holds
// it.
double fill_roundness(const ImageF& mask, int x0, int y0, int x1, int y1) {
    Moments2 m;
    for (int y = std::max(0, y0); y < std::min(mask.height(), y1); ++y) {
        const float* row = mask.row(y);
        for (int x = std::max(0, x0); x < std::min(mask.width(), x1); ++x)
            if (row[x] > 0.5f) m.add(x, y);
    }
    return m.axis_ratio();
}

// The smoothness test of the file comment: in 32 directions, 29 sky samples from 1.2 R to
// 4 R; of the directions where the luminance drops by 0.03 or more over them, the fraction
// whose largest single step is under 35 % of the drop. -1 when fewer than 8 directions can
// be tested.
double glow_smoothness(const ImageF& display, const ImageF& sky_mask, bool use_mask, double cx, double cy,
                       double radius) {
    const int w = display.width(), h = display.height();
    const double r = std::max(radius, 0.01 * std::hypot(double(w), double(h)));
    int tested = 0, smooth = 0;
    for (int a = 0; a < 32; ++a) {
        const double angle = 2.0 * std::numbers::pi * (a + 0.5) / 32.0;
        const double c = std::cos(angle), sn = std::sin(angle);
        double prev = -1, first = -1, last = -1, max_step = 0;
        bool ok = true;
        for (int k = 0; k <= 28; ++k) {
            const double d = (1.2 + 0.1 * k) * r;
            const int px = int(std::floor(cx + d * c)), py = int(std::floor(cy + d * sn));
            if (px < 0 || py < 0 || px >= w || py >= h || (use_mask && sky_mask.at(px, py, 0) <= 0.5f)) {
                ok = false;
                break;
            }
            const double l = luma(display.pixel(px, py));
            if (first < 0) first = l;
            if (prev >= 0) max_step = std::max(max_step, prev - l);
            prev = l;
            last = l;
        }
        if (!ok || first - last < 0.03) continue;
        ++tested;
        smooth += max_step < 0.35 * (first - last);
    }
    return tested >= 8 ? double(smooth) / tested : -1.0;
}

// The aureole test of the file comment, on the located sun's fill: the mean display
// luminance and warmth (R - B) / (R + B) of the sky in two rings, [1.5 R, 2 R) and [4 R,
// 4.5 R) (R the fill's radius, at least 1 % of the diagonal; 720 angles x 5 radii each),
// near minus far (untested when either ring has fewer than 100 sky samples); the white
// core (all three channels clipped) as a share of the fill, its roundness (Moments2's
// axis ratio, as fill_roundness) and whether the fill touches the frame.
struct Aureole {
    bool tested = false;
    double drop = -1.0, warming = 0.0, white = 0.0, white_roundness = 0.0;
    bool at_frame = false;
};
Aureole measure_aureole(const ImageF& display, const ImageF& sky_mask, bool use_mask, const ImageF& fill,
                        double cx, double cy, double radius, double clip_level) {
    const int w = display.width(), h = display.height();
    const double r = std::max(radius, 0.01 * std::hypot(double(w), double(h)));
    Aureole a;
    const auto ring = [&](double inner, double& lum, double& warm) {
        double ls = 0.0, ws = 0.0;
        int n = 0;
        for (int i = 0; i < 720; ++i) {
            const double angle = std::numbers::pi * i / 360.0, c = std::cos(angle), sn = std::sin(angle);
            for (int k = 0; k < 5; ++k) {
                const double d = (inner + 0.1 * k) * r;
                const int px = int(std::floor(cx + d * c)), py = int(std::floor(cy + d * sn));
                if (px < 0 || py < 0 || px >= w || py >= h || (use_mask && sky_mask.at(px, py, 0) <= 0.5f)) continue;
                const float* p = display.pixel(px, py);
                ls += luma(p);
                ws += (p[0] - p[2]) / std::max(1e-3f, p[0] + p[2]);
                ++n;
            }
        }
        if (n < 100) return false;
        lum = ls / n;
        warm = ws / n;
        return true;
    };
    double l_near = 0, w_near = 0, l_far = 0, w_far = 0;
    if (ring(1.5, l_near, w_near) && ring(4.0, l_far, w_far)) {
        a.tested = true;
        a.drop = l_near - l_far;
        a.warming = w_near - w_far;
    }
    std::int64_t area = 0;
    Moments2 core;  // the white core's positions
    // The fill lies within 10 % of the diagonal of its seed, the located sun (fill_from_seed).
    const double reach = 0.1 * std::hypot(double(w), double(h)) + 2.0;
    const int fx0 = std::max(0, int(std::floor(cx - reach))), fx1 = std::min(w, int(std::ceil(cx + reach)) + 1);
    const int fy0 = std::max(0, int(std::floor(cy - reach))), fy1 = std::min(h, int(std::ceil(cy + reach)) + 1);
    for (int y = fy0; y < fy1; ++y) {
        const float* f = fill.row(y);
        for (int x = fx0; x < fx1; ++x) {
            if (f[x] <= 0.5f) continue;
            ++area;
            a.at_frame = a.at_frame || x == 0 || y == 0 || x == w - 1 || y == h - 1;
            const float* p = display.pixel(x, y);
            if (std::min({p[0], p[1], p[2]}) < float(clip_level)) continue;
            core.add(x, y);
        }
    }
    a.white = area > 0 ? core.n / double(area) : 0.0;
    a.white_roundness = core.axis_ratio();
    return a;
}

// Where the sun is (file comment): the maximum of the sky's blurred luminance reached from
// the fill's blurred maximum; returns a full-resolution pixel (the brightest display pixel of
// the small copy's pixel found).
std::pair<int, int> locate_sun(const ImageF& display, const ImageF& sky_mask, bool use_mask,
                               const ImageF& fill) {
    const int w = display.width(), h = display.height();
    const int k = std::max(1, (std::max(w, h) + 511) / 512);
    const int sw = (w + k - 1) / k, sh = (h + k - 1) / k;
    // Box average of sky luminance (ground 0) and of the fill, k x k blocks.
    cv::Mat L(sh, sw, CV_32F, cv::Scalar(0)), F(sh, sw, CV_32F, cv::Scalar(0));
    for (int y = 0; y < h; ++y) {
        const float* f = fill.row(y);
        for (int x = 0; x < w; ++x) {
            const bool sky = !use_mask || sky_mask.at(x, y, 0) > 0.5f;
            if (sky) L.at<float>(y / k, x / k) += luma(display.pixel(x, y));
            if (f[x] > 0.5f) F.at<float>(y / k, x / k) += 1.0f;
        }
    }
    for (int j = 0; j < sh; ++j)
        for (int i = 0; i < sw; ++i) {
            const float n = float((std::min(h, (j + 1) * k) - j * k) * (std::min(w, (i + 1) * k) - i * k));
            L.at<float>(j, i) /= n;
        }
    const double sdiag = std::hypot(double(sw), double(sh));
    cv::GaussianBlur(L, L, cv::Size(0, 0), std::max(0.5, 0.01 * sdiag), 0, cv::BORDER_CONSTANT);
    // The fill's blurred maximum (first in scan order on ties).
    float top = -1.0f;
    int fx = 0, fy = 0;
    for (int j = 0; j < sh; ++j)
        for (int i = 0; i < sw; ++i)
            if (F.at<float>(j, i) > 0.0f && L.at<float>(j, i) > top) {
                top = L.at<float>(j, i);
                fx = i;
                fy = j;
            }
    // Climb: the largest value connected to it at >= 95 % of it, within 10 % of the diagonal.
    const float level = 0.95f * top;
    const double reach = 0.1 * sdiag;
    cv::Mat seen(sh, sw, CV_8U, cv::Scalar(0));
    std::vector<std::pair<int, int>> stack{{fx, fy}};
    seen.at<std::uint8_t>(fy, fx) = 1;
    float best = top;
    int bx = fx, by = fy;
    while (!stack.empty()) {
        const auto [i, j] = stack.back();
        stack.pop_back();
        const float v = L.at<float>(j, i);
        if (v > best || (v == best && (j < by || (j == by && i < bx)))) {  // ties: first in scan order
            best = v;
            bx = i;
            by = j;
        }
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                const int ni = i + di, nj = j + dj;
                if (ni < 0 || nj < 0 || ni >= sw || nj >= sh || seen.at<std::uint8_t>(nj, ni)) continue;
                if (L.at<float>(nj, ni) < level || std::hypot(double(ni - fx), double(nj - fy)) > reach) continue;
                seen.at<std::uint8_t>(nj, ni) = 1;
                stack.emplace_back(ni, nj);
            }
    }
    // The brightest sky pixel of that block.
    int px = std::min(w - 1, bx * k + k / 2), py = std::min(h - 1, by * k + k / 2);
    float peak = -1.0f;
    for (int y = by * k; y < std::min(h, (by + 1) * k); ++y)
        for (int x = bx * k; x < std::min(w, (bx + 1) * k); ++x) {
            if (use_mask && sky_mask.at(x, y, 0) <= 0.5f) continue;
            const float l = luma(display.pixel(x, y));
            if (l > peak) {
                peak = l;
                px = x;
                py = y;
            }
        }
    return {px, py};
}

}  // namespace

Status detect_sun(const ImageF& display, const ImageF& sky_mask, const SunSettings& s,
                  const ExecContext& /*ctx*/, SunObservation& obs, ImageF& sun_mask) {
    const int w = display.width(), h = display.height();
    obs = SunObservation{};
    sun_mask = ImageF(w, h, 1, 0.0f);
    if (s.mode == SunMode::none) {
        obs.source = "none";
        return Status::ok();
    }
    if (s.mode == SunMode::click) {
        if (!(s.click_x >= 0.0 && s.click_x < w && s.click_y >= 0.0 && s.click_y < h))
            return Status::invalid_argument("--sun " + std::to_string(s.click_x) + "," +
                                            std::to_string(s.click_y) + ": outside the " +
                                            std::to_string(w) + "x" + std::to_string(h) + " image");
        const double r = s.search_radius * std::hypot(double(w), double(h));
        const int cx = int(s.click_x), cy = int(s.click_y);
        int bx = cx, by = cy;
        float best = -1.0f;
        for (int y = std::max(0, int(cy - r)); y <= std::min(h - 1, int(cy + r)); ++y)
            for (int x = std::max(0, int(cx - r)); x <= std::min(w - 1, int(cx + r)); ++x) {
                if (std::hypot(double(x - cx), double(y - cy)) > r) continue;
                const float l = luma(display.pixel(x, y));
                if (l > best) {
                    best = l;
                    bx = x;
                    by = y;
                }
            }
        if (best < float(s.min_seed_luminance)) {
            char buf[160];
            std::snprintf(buf, sizeof buf,
                          "--sun %.0f,%.0f: no bright sun near the click (brightest pixel within "
                          "%.0f px has luminance %.2f < %.2f); use --no-sun if the sun is not visible",
                          s.click_x, s.click_y, r, best, s.min_seed_luminance);
            return Status::invalid_argument(buf);
        }
        fill_from_seed(display, bx, by, s, obs, sun_mask);
        obs.source = "click";
        obs.confidence = 1.0;
        obs.falloff = 1.0;
        obs.smoothness = 1.0;
        return Status::ok();
    }

    // Automatic.
    cv::Mat bright(h, w, CV_8U, cv::Scalar(0));
    const bool use_mask = !sky_mask.empty() && [&] {
        for (float v : sky_mask.data())
            if (v > 0.5f) return true;
        return false;
    }();
    for (int y = 0; y < h; ++y) {
        std::uint8_t* b = bright.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x)
            if ((!use_mask || sky_mask.at(x, y, 0) > 0.5f) && luma(display.pixel(x, y)) >= 0.95f) b[x] = 255;
    }
    cv::Mat labels, st, centroids;
    const int n = cv::connectedComponentsWithStats(bright, labels, st, centroids, 8, CV_32S);
    const double npx = double(w) * h;
    // Candidates by score (ties by label, so the order is fixed).
    std::vector<std::pair<double, int>> ranked;
    double best_score = 0.0;
    for (int i = 1; i < n; ++i) {
        const double area = st.at<int>(i, cv::CC_STAT_AREA);
        const double bw = st.at<int>(i, cv::CC_STAT_WIDTH), bh = st.at<int>(i, cv::CC_STAT_HEIGHT);
        if (area < 4) continue;
        const double aspect = std::min(bw, bh) / std::max(bw, bh);
        const double fill = std::min(1.0, area / (0.25 * std::numbers::pi * bw * bh));
        const double frac = area / npx;
        double size = 1.0;
        if (frac < 1e-5) size = frac / 1e-5;
        if (frac > 0.03) size = 0.03 / frac;
        // A blob cut by the frame is more often a clipped cloud than the sun.
        const int bx0 = st.at<int>(i, cv::CC_STAT_LEFT), by0 = st.at<int>(i, cv::CC_STAT_TOP);
        const bool edge = bx0 == 0 || by0 == 0 || bx0 + int(bw) == w || by0 + int(bh) == h;
        const double score = std::sqrt(aspect) * std::min(1.0, fill / 0.7) * size * (edge ? 0.5 : 1.0);
        best_score = std::max(best_score, score);
        if (score >= s.min_confidence) ranked.emplace_back(score, i);
    }
    std::sort(ranked.begin(), ranked.end(),
              [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
    // The best few candidates in turn: the first that shows a glow is the sun. A glint or a
    // lit cloud top that outscores the sun on shape alone no longer hides it.
    constexpr std::size_t kMaxCandidates = 5;
    const double diagonal = std::hypot(double(w), double(h));
    double first_falloff = 0.0;
    double first_x = -1.0, first_y = -1.0;
    for (std::size_t c = 0; c < std::min(kMaxCandidates, ranked.size()); ++c) {
        const int best = ranked[c].second;
        int bx = 0, by = 0;
        float peak = -1.0f;
        const int x0 = st.at<int>(best, cv::CC_STAT_LEFT), y0 = st.at<int>(best, cv::CC_STAT_TOP);
        for (int y = y0; y < y0 + st.at<int>(best, cv::CC_STAT_HEIGHT); ++y)
            for (int x = x0; x < x0 + st.at<int>(best, cv::CC_STAT_WIDTH); ++x)
                if (labels.at<int>(y, x) == best) {
                    const float l = luma(display.pixel(x, y));
                    if (l > peak) {
                        peak = l;
                        bx = x;
                        by = y;
                    }
                }
        SunObservation cand;
        ImageF cand_mask;
        std::int64_t red = 0;
        fill_from_seed(display, bx, by, s, cand, cand_mask, &red);
        cand.confidence = ranked[c].first;
        cand.falloff = glow_falloff(display, sky_mask, use_mask, cand.x, cand.y, cand.radius_px);
        if (c == 0) {
            first_falloff = cand.falloff;
            first_x = bx;
            first_y = by;
        }
        cand.smoothness = glow_smoothness(display, sky_mask, use_mask, cand.x, cand.y, cand.radius_px);
        // A runner-up must also fill a round region (the second moments' axis ratio at least
        // 0.5; a half disc is 0.28): a clipped band of haze cut by the sky border is not; and
        // a large one (radius 0.5 % of the diagonal): a city light or a glint on a cable is
        // a few pixels.
        // (The fill lies within 10 % of the diagonal of its seed.)
        const int reach = int(std::ceil(0.1 * diagonal)) + 1;
        const auto runner_up_ok = [&] {
            return cand.radius_px >= 0.005 * diagonal &&
                   fill_roundness(cand_mask, bx - reach, by - reach, bx + reach + 1, by + reach + 1) >= 0.5;
        };
        const bool smooth = cand.smoothness < 0.0 || cand.smoothness >= s.min_smoothness;
        if (cand.falloff >= s.min_falloff && smooth && red > 0 &&
            (c == 0 || runner_up_ok())) {
            // The sun where its glare peaks (file comment), its mask the fill from there; the
            // tests' figures stay the candidate's.
            const auto [sx, sy] = locate_sun(display, sky_mask, use_mask, cand_mask);
            SunObservation at;
            ImageF at_mask;
            fill_from_seed(display, sx, sy, s, at, at_mask);
            at.x = sx + 0.5;
            at.y = sy + 0.5;
            at.confidence = cand.confidence;
            at.falloff = cand.falloff;
            at.smoothness = cand.smoothness;
            const Aureole au = measure_aureole(display, sky_mask, use_mask, at_mask, at.x, at.y, at.radius_px,
                                               s.clip_level);
            at.aureole_drop = au.drop;
            at.aureole_warming = au.warming;
            const bool aureole = au.tested && au.drop >= s.min_aureole_drop && au.warming >= s.min_aureole_warming;
            const bool disc = au.white >= s.min_white_core && au.white_roundness >= 0.5 && !au.at_frame;
            if (!aureole && !disc) continue;
            obs = at;
            sun_mask = std::move(at_mask);
            obs.source = "auto";
            return Status::ok();
        }
    }
    // None: no sun (the best shape score and its glow are kept for the report).
    obs = SunObservation{};
    obs.source = "none";
    obs.confidence = best_score;
    obs.falloff = first_falloff;
    obs.candidate_x = first_x;
    obs.candidate_y = first_y;
    return Status::ok();
}


}  // namespace sunshift::analysis
