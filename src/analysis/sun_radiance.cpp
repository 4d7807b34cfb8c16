// The sun of a high-dynamic-range photo, found by its radiance.
//
// An 8-bit photo clips the sun and much of its glare at the same white, so sun.cpp must
// tell the sun from bright haze, cloud tops and glints by shape, glow and colour. A linear
// HDR photo (OpenEXR, Radiance RGBE) that records radiance above display white says it
// directly: the sun's disc is about 10^5 times as bright as the sky around it (1.6e9 against
// ~1e4 cd/m^2 at noon), and a cloud thin enough to leave the disc seen still leaves it
// hundreds of times brighter; the brightest sky without the sun (the horizon's haze, a lit
// cloud) is at most some ten times the sky's median radiance. So, with Y the linear
// luminance (Rec. 709 weights) and m the median of Y over the sky mask:
//  - the photo is tested here only when its sky holds radiance above hdr_min_peak (display
//    white is 1; an 8-bit photo's values stay at or below it and go to sun.cpp);
//  - the sun is present when the sky's peak P >= hdr_min_ratio m (200: the shared HDR
//    photos' suns are 456 (behind thin cloud), 1.8e4 and 4e5 times their sky's median; the
//    one without a sun peaks at 4 times it, in the haze over its horizon);
//  - its mask: the 8-connected pixels around the peak with Y >= max(hdr_fill_fraction P,
//    30 m), within 10 % of the diagonal (the disc and the aureole far above the sky; the
//    aureole's outer part stays sky), closed and hole-filled as a click's fill is;
//  - confidence 0.5 at P = 200 m rising to 1 at 2000 m (log scale).
// Without sky (no pixel of the mask), m is the whole image's median.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "analysis/sun_fill.h"

namespace sunshift::analysis {
namespace {

inline double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

}  // namespace

bool detect_sun_radiance(const ImageF& linear, const ImageF& sky_mask, const SunSettings& s,
                         SunObservation& obs, ImageF& sun_mask) {
    const int w = linear.width(), h = linear.height();
    const bool use_mask = !sky_mask.empty() &&
                          std::any_of(sky_mask.data().begin(), sky_mask.data().end(), [](float v) { return v > 0.5f; });
    const auto in_sky = [&](int x, int y) { return !use_mask || sky_mask.at(x, y, 0) > 0.5f; };
    std::vector<float> sky_y;
    double peak = -1.0;
    int px = 0, py = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!in_sky(x, y)) continue;
            const double l = luminance(linear.pixel(x, y));
            sky_y.push_back(float(l));
            if (l > peak) {  // first in scan order on ties: deterministic
                peak = l;
                px = x;
                py = y;
            }
        }
    if (sky_y.empty() || peak <= s.hdr_min_peak) return false;  // no radiance above white: sun.cpp
    const auto mid = sky_y.begin() + std::ptrdiff_t(sky_y.size() / 2);
    std::nth_element(sky_y.begin(), mid, sky_y.end());
    const double median = std::max(double(*mid), 1e-6);
    const double ratio = peak / median;

    obs = SunObservation{};
    sun_mask = ImageF(w, h, 1, 0.0f);
    obs.radiance_ratio = ratio;
    obs.peak_luminance = 1.0;  // display luminance of a radiance above white
    if (ratio < s.hdr_min_ratio) {
        obs.source = "none";
        obs.confidence = 0.5 * ratio / s.hdr_min_ratio;
        return true;
    }
    // The fill around the peak.
    const double level = std::max(s.hdr_fill_fraction * peak, 30.0 * median);
    const double max_r = 0.1 * std::hypot(double(w), double(h));
    cv::Rect box;
    const cv::Mat m = fill_region(w, h, px, py, max_r,
                                  [&](int x, int y) { return luminance(linear.pixel(x, y)) >= level; }, box);
    double sx = 0, sy = 0;
    std::int64_t area = 0, clipped = 0;
    for (int y = box.y; y < box.y + box.height; ++y)
        for (int x = box.x; x < box.x + box.width; ++x) {
            if (!m.at<std::uint8_t>(y, x)) continue;
            sun_mask.at(x, y, 0) = 1.0f;
            sx += x + 0.5;
            sy += y + 0.5;
            ++area;
            const float* p = linear.pixel(x, y);
            clipped += std::max({p[0], p[1], p[2]}) >= 1.0f;  // above display white
        }
    obs.present = true;
    obs.source = "auto";
    obs.area_px = area;
    obs.x = sx / double(area);
    obs.y = sy / double(area);
    obs.radius_px = std::sqrt(double(area) / std::numbers::pi);
    obs.clipped_fraction = double(clipped) / double(area);
    obs.clipped = obs.clipped_fraction > 0.5;
    obs.confidence = std::clamp(0.5 + 0.5 * std::log10(ratio / s.hdr_min_ratio), 0.5, 1.0);
    obs.falloff = 1.0;  // the radiance says it; the glow tests are for 8-bit photos
    obs.smoothness = -1.0;
    return true;
}

}  // namespace sunshift::analysis
