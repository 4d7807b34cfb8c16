// Scores of the analysis against ground truth (include/sunshift/analysis/evaluate.h).
#include <sunshift/analysis/evaluate.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sunshift::analysis {

double mask_iou(const ImageF& a, const ImageF& b) {
    std::size_t inter = 0, uni = 0;
    const std::size_t n = std::min(a.data().size(), b.data().size());
    for (std::size_t i = 0; i < n; ++i) {
        const bool x = a.data()[i] > 0.5f, y = b.data()[i] > 0.5f;
        inter += x && y;
        uni += x || y;
    }
    return uni == 0 ? 1.0 : double(inter) / double(uni);
}

double mask_agreement(const ImageF& a, const ImageF& b, const ImageF& within) {
    std::size_t agree = 0, counted = 0;
    const std::size_t n = std::min(a.data().size(), b.data().size());
    for (std::size_t i = 0; i < n; ++i) {
        if (!within.empty() && !(within.data()[i] > 0.5f)) continue;
        agree += (a.data()[i] > 0.5f) == (b.data()[i] > 0.5f);
        ++counted;
    }
    return counted == 0 ? 1.0 : double(agree) / double(counted);
}

ImageF scored_pixels(const ImageF& truth, const ImageF& within) {
    ImageF out(truth.width(), truth.height(), 1, 0.0f);
    for (std::size_t i = 0; i < out.data().size(); ++i) {
        const float t = truth.data()[i];
        const bool in = within.empty() || (i < within.data().size() && within.data()[i] > 0.5f);
        out.data()[i] = in && (t <= 0.25f || t >= 0.75f) ? 1.0f : 0.0f;
    }
    return out;
}

double Line::roll_deg() const { return std::atan(slope) * 180.0 / std::numbers::pi; }

Line horizon_line(const Scene& sc) {
    Line l;
    l.intercept_px = sc.horizon.y_left_px;
    l.slope = sc.width > 0 ? (sc.horizon.y_right_px - sc.horizon.y_left_px) / sc.width : 0.0;
    return l;
}

HorizonError horizon_error(const Line& e, const Line& t, int width, int height) {
    HorizonError r;
    // Lines, not directions: a difference of 170 degrees is one of 10.
    double d = std::fabs(e.roll_deg() - t.roll_deg());
    d = std::fmod(d, 180.0);
    r.roll_deg = std::min(d, 180.0 - d);
    r.mid_height_signed = (e.y_at(0.5 * width) - t.y_at(0.5 * width)) / std::max(1, height);
    r.mid_height = std::fabs(r.mid_height_signed);
    return r;
}

Summary summarise(std::vector<double> v) {
    Summary s;
    s.n = int(v.size());
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    s.mean = sum / v.size();
    // Nearest-rank percentiles (the median of an even count is the mean of the middle two).
    const std::size_t m = v.size() / 2;
    s.median = v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
    s.p90 = v[std::min(v.size() - 1, std::size_t(std::ceil(0.9 * v.size())) - 1)];
    s.min = v.front();
    s.max = v.back();
    return s;
}

}  // namespace sunshift::analysis
