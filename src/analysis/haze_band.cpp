// Hazy distant land above the border joins the ground (beyond the paper).
//
// Distant land is seen through the air between it and the camera. Koschmieder's law of
// aerial perspective gives its colour as
//
//     c(d) = G t(d) + S (1 - t(d)),   t(d) = exp(-beta d),
//
// G the land's own colour, S the airlight (the sky's colour at the horizon), beta the
// extinction coefficient and d the distance. Down a column from the sky, d falls from its
// largest value at the far edge of the land, so the colour steps once from S to
// G t_min + S (1 - t_min) there (the true skyline) and then ramps towards G. A gradient
// threshold (the sweep) or an edge reward (the path) stops where that ramp is steepest,
// well inside the land: on hazy frames the skyline found was a band of 2-5 % of the height
// too low, the band classed as sky, relit as sky and the horizon under it.
//
// Per column of a working copy of at most ~480 rows (f x f cell means, 3 neighbouring
// columns averaged against JPEG noise), with b the border row:
//  - the ground colour G is the mean of rows [b, b + 2 % of h);
//  - for a candidate top t, the sky is a straight line per channel fitted to the R rows
//    above t (R = 4 % of h): S(y) = a + k y, sigma its residual (RMS over channels);
//  - with dev(y) = (S(y) - c(y)) . u, u the unit vector from G to S (RGB lengths), t is the
//    top of a band when
//      * row t steps off the sky's line towards the ground, dev(t) >= max(3 sigma, 10/255)
//        (a sky darkening smoothly towards the horizon, by vignetting or a grey horizon,
//        makes no step), and every row down to b stays off by max(3 sigma, 5/255);
//      * every such row is a mix of the two colours: 0 < dev <= 1.1 |S - G| (not beyond
//        the ground: a cloud base darker than the sea under it) and its distance off the
//        S-G line at most dev / 2 + 5/255 (not a cloud of a colour of its own);
//      * the row above b has come at least halfway to G, and the step from row b - 1 to
//        b + 2 is smaller than what the band has come: the border was inside the ramp, not
//        on an edge (a sea line, a tree line or an island under a grey deck is an edge);
//    the highest such t wins (a t inside the ramp fails: its sky fit holds ramp rows and
//    sigma is large). The search reaches 10 % of h above b, and a top found at that limit
//    is a cloud's edge, not haze; a band is at least 3 working rows (anti-aliasing is not
//    haze) and S and G must differ by 25/255.
// Only columns whose border lies within 8 % of h of the horizon line are searched: land far
// enough for its air to show is seen within a few degrees of the horizon, and a border high
// above it is a cloud's or a tower's edge.
// The band is a property of the air, so it spans the distant skyline: half of the searched
// columns and a quarter of the width must find one, or the photo keeps its border (clouds
// low over the sea, a sunlit slope, a lighthouse's edge find one here and there). Bands over
// 2.5 times the photo's median band are dropped (their top is a cloud's edge). Then a
// column's band is the median of the columns within 2.5 % of the width (0 unless half of
// them found one), or its own where that is within half of the median; runs of trimmed
// columns narrower than 10 % of the width are undone (a box of ground in the sky).
// A view rolled by more than 45 degrees is searched along rows instead (its columns cross the
// band at a slant, stretched and mixed with the sky beside it): the working copy is
// transposed with the sky side on top, each photo row's border the count of sky cells from
// that side; the cells found become ground and each column's border rises over those above
// it (median over 2.5 % of the width each side).
// Full-resolution rows move up by the band's height in rows of f, onto the strongest
// downward-darkening grey step within one cell, and become the border's barrier there (the
// sky mask's refinement gives nothing below it back to the sky).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>

#include "analysis/cells.h"
#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr float kMinDeviation = 5.0f / 255.0f;  // off the sky's line, below the top
constexpr float kMinStep = 10.0f / 255.0f;      // the step at the top (RGB length)
constexpr float kMinContrast = 25.0f / 255.0f;  // sky and land must differ to tell a mix
constexpr float kRampAtBorder = 0.5f;           // the row above b: at least halfway to G
constexpr float kBorderStep = 1.0f;             // the border's own step, of the band's
constexpr float kBeyondGround = 1.1f;           // dev / |S - G| at most (noise)
constexpr int kMinBand = 3;                     // working rows
constexpr double kMinFoundNear = 0.5;           // of the columns near the horizon
constexpr double kMinFoundWidth = 0.25;         // of the width
constexpr double kMaxBandOverTypical = 2.5;     // a band this much above the median is no haze
constexpr double kMinRun = 0.10;                // narrowest run of trimmed columns, of the width
constexpr double kNearHorizon = 0.08;           // of the height, border to horizon line

inline float grey_at(const float* p) { return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]; }

struct Rgb {
    float v[3] = {0, 0, 0};
};

// Median of v over [x - reach, x + reach] clipped to v; `scratch` is reused.
int median_around(const std::vector<int>& v, int x, int reach, std::vector<int>& scratch) {
    const int n = int(v.size());
    scratch.assign(v.begin() + std::max(0, x - reach), v.begin() + std::min(n, x + reach + 1));
    std::nth_element(scratch.begin(), scratch.begin() + scratch.size() / 2, scratch.end());
    return scratch[scratch.size() / 2];
}

// Height of the haze band above row b of one column profile (rows 0..h-1), 0 if none.
int column_band(const std::vector<Rgb>& c, int b, int fit_rows, int max_band, int ground_rows) {
    const int h = int(c.size());
    if (b <= fit_rows + kMinBand || b >= h - 1) return 0;
    Rgb g;
    const int g1 = std::min(h, b + ground_rows);
    for (int y = b; y < g1; ++y)
        for (int k = 0; k < 3; ++k) g.v[k] += c[std::size_t(y)].v[k] / float(g1 - b);

    // A top at the search's limit is a cloud's edge or a band too tall to tell from the
    // sky: the column then has none.
    const int first = std::max(fit_rows, b - max_band);
    for (int t = first; t <= b - kMinBand; ++t) {
        const int y0 = t - fit_rows;
        // Least-squares line per channel over [y0, t), x = y - y0.
        double sx = 0, sxx = 0;
        double sc[3] = {0, 0, 0}, sxc[3] = {0, 0, 0};
        for (int y = y0; y < t; ++y) {
            const double x = y - y0;
            sx += x;
            sxx += x * x;
            for (int k = 0; k < 3; ++k) {
                sc[k] += c[std::size_t(y)].v[k];
                sxc[k] += x * c[std::size_t(y)].v[k];
            }
        }
        const double n = fit_rows, den = n * sxx - sx * sx;
        double slope[3], icpt[3];
        for (int k = 0; k < 3; ++k) {
            slope[k] = den > 0 ? (n * sxc[k] - sx * sc[k]) / den : 0.0;
            icpt[k] = (sc[k] - slope[k] * sx) / n;
        }
        double ss = 0.0;
        for (int y = y0; y < t; ++y)
            for (int k = 0; k < 3; ++k) {
                const double r = c[std::size_t(y)].v[k] - (icpt[k] + slope[k] * (y - y0));
                ss += r * r;
            }
        const float sigma = float(std::sqrt(ss / (3.0 * n)));
        const float need = std::max(3.0f * sigma, kMinDeviation);

        bool ok = true;
        float dev_last = 0.0f, contrast = 0.0f, dir[3] = {0, 0, 0};
        for (int y = t; y < b && ok; ++y) {
            float s[3], u[3], len = 0.0f;
            for (int k = 0; k < 3; ++k) {
                s[k] = float(icpt[k] + slope[k] * (y - y0));
                u[k] = s[k] - g.v[k];
                len += u[k] * u[k];
            }
            len = std::sqrt(len);
            if (len < kMinContrast) { ok = false; break; }
            float dev = 0.0f, d[3];
            for (int k = 0; k < 3; ++k) {
                d[k] = s[k] - c[std::size_t(y)].v[k];
                dev += d[k] * u[k] / len;
            }
            float perp = 0.0f;
            for (int k = 0; k < 3; ++k) {
                const float q = d[k] - dev * u[k] / len;
                perp += q * q;
            }
            // A mix lies between the two colours: not beyond the ground (a cloud base
            // darker than the sea under it), nor off their line.
            ok = dev >= (y == t ? std::max(need, kMinStep) : need) && dev <= kBeyondGround * len &&
                 std::sqrt(perp) <= 0.5f * dev + kMinDeviation;
            dev_last = dev;
            contrast = len;
            for (int k = 0; k < 3; ++k) dir[k] = u[k] / len;
        }
        if (!ok || dev_last < kRampAtBorder * contrast) continue;
        // The border has no edge of its own: its step from row b - 1 to b + 2 towards the
        // ground (a cell's b is its highest column's) is smaller than what the band has
        // already come (a tree line or an island under a grey cloud deck is an edge; land
        // under haze ramps on).
        const std::size_t below = std::size_t(std::min(h - 1, b + 2));
        float step = 0.0f;
        for (int k = 0; k < 3; ++k) step += (c[std::size_t(b - 1)].v[k] - c[below].v[k]) * dir[k];
        if (step <= kBorderStep * dev_last) return t == first ? 0 : b - t;
    }
    return 0;
}

// The kept band height of each column of a working copy (`colour`, w x h), given its border
// rows b and the horizon's row per column; all 0 when the photo shows no haze.
std::vector<int> working_bands(const ImageF& colour, const std::vector<int>& b, const std::vector<double>& horizon_row,
                               const ExecContext& ctx) {
    const int w = colour.width(), h = colour.height();
    const int fit_rows = std::max(4, int(std::lround(0.04 * h)));
    const int max_band = std::max(kMinBand, int(std::lround(0.10 * h)));
    const int ground_rows = std::max(2, int(std::lround(0.02 * h)));
    // Only near the horizon: land far enough for its air to show is seen within a few
    // degrees of it (a border high above it is a cloud's or a tower's edge).
    const int near = std::max(2, int(std::lround(kNearHorizon * h)));
    const auto searched = [&](int x) {
        return b[std::size_t(x)] < h && std::fabs(b[std::size_t(x)] - horizon_row[std::size_t(x)]) <= near;
    };

    std::vector<int> band(std::size_t(w), 0);
    imaging::parallel_ranges(w, ctx, [&](int x0, int x1) {
        std::vector<Rgb> prof(static_cast<std::size_t>(h));
        for (int x = x0; x < x1; ++x) {
            if (!searched(x)) continue;
            const int xa = std::max(0, x - 1), xb = std::min(w - 1, x + 1);
            for (int y = 0; y < h; ++y) {
                Rgb& p = prof[std::size_t(y)];
                p = Rgb{};
                for (int xx = xa; xx <= xb; ++xx)
                    for (int k = 0; k < 3; ++k) p.v[k] += colour.at(xx, y, k) / float(xb - xa + 1);
            }
            band[std::size_t(x)] = column_band(prof, b[std::size_t(x)], fit_rows, max_band, ground_rows);
        }
    });

    // Haze is a property of the air: where it shows, it shows along most of the distant
    // skyline. Half the columns whose border is near the horizon, and a quarter of the
    // width, must find a band, or the photo has none (clouds low over the sea, a tower's
    // edge, a sunlit slope find one here and there).
    std::vector<int> kept(std::size_t(w), 0);
    int near_columns = 0, found = 0;
    for (int x = 0; x < w; ++x)
        if (searched(x)) {
            ++near_columns;
            found += band[std::size_t(x)] > 0;
        }
    if (found < kMinFoundNear * near_columns || found < kMinFoundWidth * w) return kept;

    // The band's height follows the distance of the far land, which changes slowly along a
    // skyline: a column whose band is more than 2.5 times the photo's median band found its
    // top on something else (a cloud's lower edge above the haze; relit, a box cut out of
    // the sky).
    std::vector<int> heights;
    for (int v : band)
        if (v > 0) heights.push_back(v);
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    const double typical = heights[heights.size() / 2];
    for (int& v : band)
        if (v > kMaxBandOverTypical * typical) v = 0;

    // Coherence over 2.5 % of the width on each side.
    const int reach = std::max(2, int(std::lround(0.025 * w)));
    std::vector<int> window;
    for (int x = 0; x < w; ++x) {
        const int med = median_around(band, x, reach, window);  // 0 unless half the window has a band
        if (med == 0) continue;
        const int own = band[std::size_t(x)];
        kept[std::size_t(x)] = (own > 0 && std::abs(own - med) * 2 <= med) ? own : med;
    }

    // A run of trimmed columns narrower than 10 % of the width is a block, not a skyline:
    // it stays as it was (relit, it would stand out as a box of ground in the sky).
    detail::drop_short_runs(kept, std::max(2, int(std::lround(kMinRun * w))));
    return kept;
}

// Steeply rolled views (|roll| > 45 degrees): a column crosses the band at a slant, and its
// ramp is stretched and mixed with the sky beside it. The search then runs along rows, on
// the working copy transposed so that the sky side is on top: a transposed column is a row
// of the photo, its border the count of sky cells from the sky side. Returns the working
// cells that become ground (w x h, row-major).
std::vector<char> rolled_cells(const ImageF& colour, const std::vector<int>& b, const Horizon& horizon, int f,
                               int W, const ExecContext& ctx) {
    const int w = colour.width(), h = colour.height();
    const bool sky_right = horizon.theta_deg > 0.0;  // the line descends to the right
    const auto src_x = [&](int yt) { return sky_right ? w - 1 - yt : yt; };
    ImageF t(h, w, 3);
    for (int yt = 0; yt < w; ++yt)
        for (int xt = 0; xt < h; ++xt)
            for (int k = 0; k < 3; ++k) t.at(xt, yt, k) = colour.at(src_x(yt), xt, k);
    std::vector<int> bt(std::size_t(h), 0);
    std::vector<double> ht(std::size_t(h), 0.0);
    const double slope = (horizon.y_right_px - horizon.y_left_px) / W;
    for (int y = 0; y < h; ++y) {
        int n = 0;
        while (n < w && y < b[std::size_t(src_x(n))]) ++n;
        bt[std::size_t(y)] = n;
        const double xh = ((y + 0.5) * f - horizon.y_left_px) / slope / f;  // working column
        ht[std::size_t(y)] = sky_right ? w - xh : xh;
    }
    const std::vector<int> kept = working_bands(t, bt, ht, ctx);
    std::vector<char> cells(std::size_t(w) * std::size_t(h), 0);
    for (int y = 0; y < h; ++y)
        for (int k = 0; k < kept[std::size_t(y)]; ++k) {
            const int yt = bt[std::size_t(y)] - 1 - k;
            if (yt >= 0) cells[std::size_t(y) * std::size_t(w) + std::size_t(src_x(yt))] = 1;
        }
    return cells;
}

}  // namespace

SkyBorder trim_haze_band(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                         const SkySegmentSettings& s, const ExecContext& ctx) {
    const int W = display.width(), H = display.height();
    SkyBorder out = border;
    out.haze_px = 0;
    if (!s.haze || W < 8 || H < 32 || int(border.rows.size()) != W) return out;
    if (horizon.method != "line" && horizon.method != "skyline" && horizon.method != "override") return out;

    const int f = std::max(1, int(std::ceil(H / 480.0)));
    const ImageF colour = imaging::downsample(display, f, ctx);
    const int w = colour.width(), h = colour.height();

    // The border at the working scale: the highest row of each cell's columns (a cell the
    // border crosses is partly ground).
    std::vector<int> b(std::size_t(w), h);
    for (int X = 0; X < W; ++X) {
        int& v = b[std::size_t(X / f)];
        v = std::min(v, border.rows[std::size_t(X)] / f);
    }

    // Full-resolution rows per column, from the rows of ground above the border.
    const auto apply = [&](int X, int row) {
        const int old = border.rows[std::size_t(X)];
        row = std::clamp(row, 0, old);
        out.haze_px += old - row;
        out.rows[std::size_t(X)] = row;
        // The band is ground: the sky mask's refinement must not give it back to the sky
        // (it is smooth and nearly the sky's colour).
        if (out.barrier.empty()) out.barrier.assign(std::size_t(W), H);
        out.barrier[std::size_t(X)] = std::min(out.barrier[std::size_t(X)], row);
    };

    if (std::fabs(horizon.theta_deg) > 45.0) {
        // Per working column, the cells of ground above its border, then the median over
        // 2.5 % of the width on each side (a row whose sky run the border interrupted trims
        // its cells elsewhere and left a sliver of sky standing).
        const std::vector<char> cells = rolled_cells(colour, b, horizon, f, W, ctx);
        std::vector<int> up(static_cast<std::size_t>(w), 0), window;
        const int reach = std::max(2, int(std::lround(0.025 * w)));
        for (int x = 0; x < w; ++x) {
            int y = b[std::size_t(x)] - 1;
            while (y >= 0 && cells[std::size_t(y) * std::size_t(w) + std::size_t(x)]) --y;
            up[std::size_t(x)] = b[std::size_t(x)] - 1 - y;
        }
        std::vector<int> rise(static_cast<std::size_t>(w));
        for (int x = 0; x < w; ++x) rise[std::size_t(x)] = median_around(up, x, reach, window);
        for (int X = 0; X < W; ++X) {
            const int x = X / f;
            if (rise[std::size_t(x)] > 0) apply(X, (b[std::size_t(x)] - rise[std::size_t(x)]) * f);
        }
        return out;
    }

    std::vector<double> horizon_row(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x)
        horizon_row[std::size_t(x)] =
            (horizon.y_left_px + (horizon.y_right_px - horizon.y_left_px) * (x + 0.5) * f / W) / f;
    const std::vector<int> kept = working_bands(colour, b, horizon_row, ctx);
    for (int X = 0; X < W; ++X) {
        const int n = kept[std::size_t(X / f)];
        if (n == 0) continue;
        const int old = border.rows[std::size_t(X)];
        int row = std::max(0, old - n * f);
        if (f > 1) {
            // The strongest darkening step (grey falls going down) within one cell.
            const int lo = std::max(1, row - f), hi = std::min(old - 1, row + f);
            float best = -1.0f;
            for (int Y = lo; Y <= hi; ++Y) {
                const float g = grey_at(display.pixel(X, Y - 1)) - grey_at(display.pixel(X, Y));
                if (g > best) { best = g; row = Y; }
            }
        }
        apply(X, row);
    }
    return out;
}

}  // namespace sunshift::analysis
