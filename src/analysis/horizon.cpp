// Horizon line (paper 4.1) and the camera orientation that reproduces it (4.3).
//
// The paper used a network (Workman et al. 2016). Ours is classical and works from the sky
// border found by Shen & Wang's sweep:
//  1. "line": if most border columns lie on one straight line (a sea or plain horizon, a
//     tilted UAV view), that line is the horizon. Found by an exhaustive two-point search
//     over 64 evenly spaced border samples (deterministic; no random sampling), scored by
//     inliers over all columns, then refit by least squares on the inliers; a tight
//     tolerance first, then a medium and a loose one that need more support (the loose one
//     a clearly rolled line too).
//  2. "skyline": otherwise the border is a skyline of mountains, trees or buildings, which
//     stands above the true horizon. The camera is assumed level (roll 0, as most landscape
//     photos are) and the horizon put through the lowest sky the border reaches (its 90th
//     percentile row over the columns
//     where it ends inside the image), the lowest place it can be without hiding visible sky below it.
//  3. no sky: at the top edge ("none"); all sky: at the bottom edge ("sky_only").
// Each carries a confidence in [0, 1]: override 1; a line 0.5 + 0.5 support (the medium
// test's 0.45 + 0.4 support, the loose test's 0.4 + 0.3 support); a skyline 0.4 (its roll is assumed); sky only 0.1 (a guess:
// render puts the sun by elevation, and a user can give --horizon); none 0.
// An override (two points, or angle + height) replaces all of this.
//
// Camera (pinhole, vertical fov v, focal f = (H/2) / tan(v/2) pixels): the horizon is the
// vanishing line of the horizontal plane; it is rotated by the camera roll and lies at
// f tan(pitch) from the principal point, below it when the camera looks up. Hence
// roll = theta and pitch = atan(rho / f).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sunshift::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Fill y_left / y_right from theta and rho.
void fill_crossings(Horizon& h, int width, int height) {
    const double t = h.theta_deg * kDeg, cx = 0.5 * width, cy = 0.5 * height;
    const auto y_at = [&](double x) { return cy + (h.rho_px + std::sin(t) * (x - cx)) / std::cos(t); };
    h.y_left_px = y_at(0.0);
    h.y_right_px = y_at(double(width));
}

// A sky-only photo's horizon is a guess below the frame (confidence 0.1); no sky: 0.
Horizon guessed(Horizon h) {
    h.confidence = h.method == "sky_only" ? 0.1 : 0.0;
    return h;
}

Horizon level_at(double y, int width, int height, const char* method) {
    Horizon h;
    h.theta_deg = 0.0;
    h.rho_px = y - 0.5 * height;
    h.method = method;
    fill_crossings(h, width, height);
    return h;
}

}  // namespace

Horizon horizon_from_points(double x1, double y1, double x2, double y2, int width, int height) {
    Horizon h;
    double t = std::atan2(y2 - y1, x2 - x1);
    // A line has no direction: keep theta in (-90, 90].
    if (t > std::numbers::pi / 2) t -= std::numbers::pi;
    if (t <= -std::numbers::pi / 2) t += std::numbers::pi;
    h.theta_deg = t / kDeg;
    // rho = n . (P - C) with the downward normal n = (-sin t, cos t).
    h.rho_px = -std::sin(t) * (x1 - 0.5 * width) + std::cos(t) * (y1 - 0.5 * height);
    h.method = "override";
    h.confidence = 1.0;
    fill_crossings(h, width, height);
    return h;
}

Horizon estimate_horizon(const SkyBorder& border, int width, int height,
                         const HorizonSettings& s) {
    if (s.x1 && s.y1 && s.x2 && s.y2) return horizon_from_points(*s.x1, *s.y1, *s.x2, *s.y2, width, height);
    if (s.angle_deg && s.height_px) {
        const double t = *s.angle_deg * kDeg, cx = 0.5 * width;
        return horizon_from_points(cx - 100.0, *s.height_px - 100.0 * std::tan(t), cx + 100.0,
                                   *s.height_px + 100.0 * std::tan(t), width, height);
    }
    // Columns where the border lies inside the image.
    std::vector<int> xs;
    for (int x = 0; x < width; ++x) {
        const int b = border.rows[std::size_t(x)];
        if (b > 0 && b < height) xs.push_back(x);
    }
    std::int64_t sky_px = 0;
    for (int b : border.rows) sky_px += b;
    const double sky_fraction = double(sky_px) / (double(width) * height);
    if (sky_fraction < 0.005) return level_at(0.0, width, height, "none");  // confidence 0
    if (xs.size() < std::size_t(std::max(2, width / 20)))
        return guessed(level_at(sky_fraction > 0.5 ? double(height) : 0.0, width, height,
                                sky_fraction > 0.5 ? "sky_only" : "none"));

    // 1. Straight line through two of 64 evenly spaced samples, most inliers over all columns:
    //    first with the tight tolerance (a sea or a plain), then with a loose one, 2.5 % of
    //    the height, that a bumpy tree line or field edge of a rolled UAV view needs but that
    //    must then hold 80 % of the columns where the line is inside the image (a mountain
    //    ridge is rarely that straight across the frame) and be rolled by 8 degrees or more.
    const double max_slope = std::tan(s.max_roll_deg * kDeg);
    const int ns = std::min<int>(64, int(xs.size()));
    std::vector<int> sample(static_cast<std::size_t>(ns));
    for (int i = 0; i < ns; ++i) sample[std::size_t(i)] = xs[std::size_t(std::int64_t(i) * (xs.size() - 1) / std::max(1, ns - 1))];
    const auto fit = [&](double tol, double support, int& best_inliers, double& best_a, double& best_c) {
        best_inliers = -1;
        best_a = best_c = 0.0;  // y = a x + c
        for (int i = 0; i < ns; ++i)
            for (int j = i + 1; j < ns; ++j) {
                const int xa = sample[std::size_t(i)], xb = sample[std::size_t(j)];
                if (xb - xa < width / 8) continue;  // too short a baseline to give the angle
                const double a = double(border.rows[std::size_t(xb)] - border.rows[std::size_t(xa)]) / (xb - xa);
                if (std::fabs(a) > max_slope) continue;
                const double c = border.rows[std::size_t(xa)] - a * xa;
                const double band = tol * std::sqrt(1.0 + a * a);
                int inliers = 0;
                for (int x : xs)
                    if (std::fabs(border.rows[std::size_t(x)] - (a * x + c)) <= band) ++inliers;
                if (inliers > best_inliers) {
                    best_inliers = inliers;
                    best_a = a;
                    best_c = c;
                }
            }
        // Support is measured over the columns where the line lies inside the image: a
        // steeply rolled horizon leaves through the top or the bottom and the columns beyond
        // say nothing. At least 35 % of the width must be on it all the same (a short steep
        // flank of a mountain is no horizon).
        int line_columns = 0;
        for (int x = 0; x < width; ++x) {
            const double y = best_a * (x + 0.5) + best_c;
            line_columns += y > 0.0 && y < height;
        }
        if (!(best_inliers > 0 && double(best_inliers) >= support * std::max(1, line_columns) &&
              double(best_inliers) >= 0.35 * width))
            return false;
        // Least-squares refit on the inliers (pixel centres at x + 0.5).
        double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
        const double band = tol * std::sqrt(1.0 + best_a * best_a);
        for (int x : xs) {
            const double y = border.rows[std::size_t(x)];
            if (std::fabs(y - (best_a * x + best_c)) > band) continue;
            const double px = x + 0.5;
            sx += px; sy += y; sxx += px * px; sxy += px * y; n += 1;
        }
        const double den = n * sxx - sx * sx;
        if (den > 0) {
            best_a = (n * sxy - sx * sy) / den;
            best_c = (sy - best_a * sx) / n;
        }
        return true;
    };
    int best_inliers = -1;
    double best_a = 0.0, best_c = 0.0;
    // Three tests, from tight to loose; the looser a test, the more of the frame it must hold
    // (or the more rolled it must be), and the lower the confidence it gives.
    int test = 0;  // 0 tight, 1 medium, 2 loose
    bool line = fit(s.line_tolerance * height, s.min_line_support, best_inliers, best_a, best_c);
    if (!line) {
        // A plain's far edge seen slightly rolled (hedges, field edges: a few pixels of bumps)
        // misses the tight band but lies within twice it almost everywhere; a mountain or
        // tree skyline that happens to slope does not (at most two thirds of the shared
        // skyline photos' columns). This test takes rolls under the loose test's minimum.
        test = 1;
        line = fit(s.medium_line_tolerance * height, s.medium_line_support, best_inliers, best_a, best_c);
    }
    if (!line) {
        test = 2;
        // The loose test only for a clearly rolled line: a bumpy skyline fitted within a few
        // degrees of level is as likely a tree line on a level ground (the level skyline
        // rule is then as close).
        line = fit(s.loose_line_tolerance * height, s.loose_line_support, best_inliers, best_a, best_c) &&
               std::fabs(std::atan(best_a)) >= s.loose_line_min_roll_deg * kDeg;
        if (!line) best_inliers = -1;
    }
    if (line) {
        Horizon h = horizon_from_points(0.0, best_c, double(width), best_a * width + best_c, width, height);
        h.method = "line";
        h.support = double(best_inliers) / width;
        constexpr double kBase[3] = {0.5, 0.45, 0.4}, kGain[3] = {0.5, 0.4, 0.3};
        h.confidence = kBase[test] + kGain[test] * std::min(1.0, h.support);
        return h;
    }
    // 2. Irregular skyline: level, through the lowest sky (95th percentile of the border).
    // Columns open to the bottom (sky seen through a gap, a reflection, glare) say nothing
    // about the horizon and are left out.
    std::vector<int> rows;
    for (int b : border.rows)
        if (b > 0 && b < height - 1) rows.push_back(b);
    if (rows.empty()) return guessed(level_at(double(height), width, height, "sky_only"));
    std::sort(rows.begin(), rows.end());
    const double y = rows[std::size_t(0.9 * double(rows.size() - 1))];
    Horizon h = level_at(y, width, height, "skyline");
    h.support = best_inliers > 0 ? double(best_inliers) / width : 0.0;
    h.confidence = 0.4;  // a level camera assumed; the height is a bound, not a fit
    return h;
}

CameraEstimate camera_from_horizon(const Horizon& h, int /*width*/, int height, double vfov_deg) {
    CameraEstimate c;
    c.vfov_deg = vfov_deg;
    const double f = 0.5 * height / std::tan(0.5 * vfov_deg * kDeg);
    c.roll_deg = h.theta_deg;
    c.pitch_deg = std::atan(h.rho_px / f) / kDeg;
    return c;
}

void choose_vfov(const CameraIntrinsicsSettings& s, const io::ImageInfo& info, CameraEstimate& c) {
    if (s.vfov_deg) {
        c.vfov_deg = *s.vfov_deg;
        c.vfov_source = "flag";
    } else if (info.vfov_deg && *info.vfov_deg > 1.0 && *info.vfov_deg < 170.0) {
        c.vfov_deg = *info.vfov_deg;
        c.vfov_source = "exif";
    } else {
        c.vfov_deg = s.default_vfov_deg;
        c.vfov_source = "default";
    }
}

}  // namespace sunshift::analysis
