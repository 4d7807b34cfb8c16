// Extending the sky border through smooth cloud regions (beyond the paper).
//
// Shen & Wang's border is the first strong gradient of a column. The paper's blue reset
// lets it pass bright white cloud, but grey cloud bases, dark storm decks and orange or
// purple sunset clouds have blue below 128 and stop it at their first edge: everything
// below becomes "ground" (rectangular cloud blocks once relit), and where every column
// stops at once the photo is called sky-less. What separates a cloud from the ground
// below it is texture at the finest scale: cloud interiors are smooth, while vegetation,
// rock, buildings and ripples keep a pixel-scale gradient everywhere.
//
// On cells of f x f pixels (f ~ height / 400), T = mean |dI/dx| + |dI/dy| of the grey
// image (8-bit units) at full resolution, then a 3 x 3 cell box. A cell is sky-like when
//   T < tau = max(T_sky + k (T_ground - T_sky), 2.5),
// T_sky the median T above the border (or of the top rows when there is none), T_ground
// the median of the bottom quarter, k = settings.extend_texture (0.25); 2.5 is the texture
// of a JPEG-smooth sky, so an all-sky or motion-blurred photo still has sky-like cells.
// Bright neutral cells (cumulus tops, bumpy at the pixel scale) may reach 2.4 k. Never
// sky-like: vegetation (green above red and blue) and silhouettes (darker than 45 % of the
// sky's median luminance; not when the walk darkened into them gradually, through smooth
// cells, as into a storm deck, rather than across an edge), nor any dark cell when the
// "ground" is cloud: the bottom quarter smoother than
// the sky above the border (T_ground < T_sky) and a tenth or more of the cells below the
// border brighter than the sky's median. Land is textured at the pixel scale or, at dusk
// and in fog, darker than the sky; dark cumulus banks at dusk are neither (sunlit tops
// and gaps of clear sky among them), and their silhouettes stopped every walk (a sky-only
// photo split into sky and "ground").
//
// A silhouette photo is the exception to texture: where the ground (bottom quarter) is a
// black cut-out, its 90th percentile under 8 % of the sky's median luminance, a cloud deck
// may be far more textured than the ground (a ridge at sunset under dark cumulus: at 640 px
// the deck measures 3-8, the black ridge 1-2), so every cell brighter than three times
// that percentile (at least 0.06) and not vegetation is sky-like (SkyBorder::
// silhouette_ground). Of the shared photos only the sunset ridge is one (0.021 against a
// sky median of 0.32; the nearest, the rock occluder's dark rock, 0.11 of its sky).
//
// Each column walks down from its border: sky-like cells extend the sky, runs of other
// cells up to a gap (2 % of the height; cloud edges are thin lines of texture) are
// crossed, a longer run ends it. Bright near-neutral cells (luminance above the ground's
// 95th percentile and 1.2 times the sky's median, chroma under 30 %) do not count toward
// the run: a sunlit cumulus top is as textured as the ground at the pixel scale over a
// fifth of the cloud's height and stopped every walk at the sweep's border (the palm
// island's cumulus stayed ground, as blocks). They extend nothing by themselves.
// A walk does not cross an outline where the sweep stopped: a first run darker than the
// cells on both sides of it by 0.08, with another colour beyond it (its chromaticity, (R - B)
// or (G - (R + B) / 2) over the luminance, differs by more than 0.12). The sweep stopped on a
// roof's trim, and below it lies a painted wall as smooth as cloud (the lighthouse
// portrait's shaded gable: warm grey under a neutral overcast, relit as a box of sky). A
// wire, a branch or a drone across the sky has the same sky on both sides and is crossed;
// a cloud's edge is a step from one brightness to another, no line darker than both. Only
// the first run: deeper down, a walk that has found sky-like cells is inside its cloud.
// Smooth water is the danger, so the walks are bounded:
//  - by a trusted horizon of the unextended border (horizon_trusted);
//  - by a shore: a near-level straight line that at least 40 % of the columns cross when
//    walking from the top (Hough votes over slope and intercept). The mask adds no sky
//    below it, and where the sweep's own sky reaches far below it (an eighth of the
//    height, in 5 % of the columns: a reflection) that sky is cut back to it. Where no
//    line is crossed, a level line where 40 % of those walks stop is a shore when the
//    sweep's sky reaches as far below it (a horizon band thicker than the gap);
//  - by ground: a walk that reaches the image bottom found none, and its column keeps its
//    border unless 70 % of the columns do so (a photo of sky only).
// A median over 2 % of the width removes single deep columns (a smooth pole); a 1-D
// closing over 5 % of the width on each side then fills narrow dips, columns that a dark cloud stopped
// between columns that walked on (blocks of ground hanging in the sky once relit). The
// result is a border again, so the horizon, mask refinement and alpha that follow see one
// sky.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/cells.h"
#include "analysis/vegetation.h"
#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr double kSmoothFloor = 2.5;  // texture of a JPEG-smooth sky, 8-bit units
constexpr float kOutline = 0.08f;      // an outline's darkness below both its sides (display)
constexpr float kSameColour = 0.12f;   // largest chromaticity difference of one sky on both sides

using detail::median_of;

// The value at rank q (n - 1) of v (nearest rank below); `fallback` for an empty v.
double quantile_of(std::vector<float> v, double q, double fallback) {
    if (v.empty()) return fallback;
    const std::size_t k = std::size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

}  // namespace

bool horizon_trusted(const SkyBorder& border, const Horizon& horizon, int height) {
    if (horizon.method == "override") return true;
    if (border.rows.empty() || height <= 0) return false;
    double sky = 0.0;
    for (int b : border.rows) sky += b;
    sky /= double(border.rows.size()) * height;
    const bool below_top = 0.5 * (horizon.y_left_px + horizon.y_right_px) > 0.05 * height;
    return below_top && sky >= 0.15 && (horizon.method == "line" || horizon.method == "skyline");
}

SkyBorder extend_sky_border(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                            const SkySegmentSettings& s, double max_roll_deg, const ExecContext& ctx) {
    SkyBorder out = border;
    const int w = display.width(), h = display.height();
    if (!s.extend || w < 8 || h < 8) return out;
    const int f = std::max(1, int(std::lround(h / 400.0)));
    const int cw = (w + f - 1) / f, ch = (h + f - 1) / f;

    // Per cell: the texture at the finest scale and the mean colour (cells.h).
    ImageF texture, colour;
    detail::cell_texture_colour(display, f, ctx, texture, colour);

    // The border in cell rows (the highest of the cell's columns).
    std::vector<int> cell_border(static_cast<std::size_t>(cw));
    for (int c = 0; c < cw; ++c) {
        int b = h;
        for (int x = c * f; x < std::min(w, c * f + f); ++x) b = std::min(b, border.rows[std::size_t(x)]);
        cell_border[std::size_t(c)] = b / f;
    }

    // Reference texture levels.
    std::vector<float> sky_t, ground_t, top_t, sky_l, top_l, ground_l;
    const auto lum_of = [](const float* p) { return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]; };
    for (int r = 0; r < ch; ++r)
        for (int c = 0; c < cw; ++c) {
            const float v = texture.at(c, r, 0);
            if (r + 1 < cell_border[std::size_t(c)]) {
                sky_t.push_back(v);
                sky_l.push_back(lum_of(colour.pixel(c, r)));
            }
            if (r >= ch - ch / 4) {
                ground_t.push_back(v);
                ground_l.push_back(lum_of(colour.pixel(c, r)));
            }
            if (r < std::max(1, ch / 10)) {
                top_t.push_back(v);
                top_l.push_back(lum_of(colour.pixel(c, r)));
            }
        }
    const bool have_sky = sky_t.size() > std::size_t(cw * ch / 50);
    const double t_ground = median_of(ground_t);
    const double t_sky = have_sky ? median_of(sky_t) : median_of(top_t);
    const double sky_median = have_sky ? median_of(sky_l) : median_of(top_l);
    // The ground is cloud: its bottom quarter smoother than the sky (or the top rows), and a
    // tenth of what lies below the border brighter than the sky's median (not a dusk
    // silhouette nor fog over dark water, which are darker). On the shared photos this
    // holds for the dusk cumulus alone; the nearest others are fog over a lake (3 % brighter)
    // and a backlit meadow (6 %, green).
    bool cloud_below = false;
    if (t_ground < t_sky) {
        std::int64_t below = 0, brighter = 0;
        for (int c = 0; c < cw; ++c)
            for (int r = cell_border[std::size_t(c)]; r < ch; ++r) {
                ++below;
                brighter += lum_of(colour.pixel(c, r)) > sky_median;
            }
        cloud_below = below > 0 && 10 * brighter >= below;
    }
    out.cloud_below = cloud_below;
    // Silhouettes: darker than 45 % of the sky's median (display units), or near black; none
    // when the ground is cloud.
    const double dark = cloud_below ? -1.0 : std::max(0.06, 0.45 * sky_median);
    // JPEG-smooth sky measures 1-3 here whatever the ground: the floor keeps an all-sky or a
    // motion-blurred photo (no texture contrast) from stopping every walk at once.
    const double tau = std::max(t_sky + s.extend_texture * (t_ground - t_sky), kSmoothFloor);
    // Bright neutral cells (cumulus tops, bumpy at the pixel scale) are allowed more.
    const double tau_white = std::max(t_sky + 2.4 * s.extend_texture * (t_ground - t_sky), kSmoothFloor);
    out.extend_tau = tau;
    // Brighter than the ground ever is (its 95th percentile) and than the sky's median by a
    // fifth: a sunlit cumulus top, as textured as the ground at the pixel scale.
    const double ground_p95 = quantile_of(ground_l, 0.95, 1.0);
    const double bright = std::max(ground_p95, 1.2 * sky_median) + 0.03;

    const auto green = [&](int c, int r) {
        const float* p = colour.pixel(c, r);
        return detail::is_green(p[0], p[1], p[2]);
    };
    // A silhouette photo: the ground (bottom quarter) is a black cut-out, its 90th
    // percentile under 8 % of the sky's median luminance (a ridge against a sunset). Its
    // ground is as smooth as the sky or smoother, so texture cannot tell a textured cloud
    // deck from it (and a deck's texture per pixel grows as the photo shrinks); its
    // darkness can: every cell brighter than three times that percentile (at least 0.06)
    // and not vegetation is sky-like, whatever its texture.
    const double ground_p90 = quantile_of(ground_l, 0.9, 1.0);
    const bool silhouette_ground = !cloud_below && ground_p90 < 0.08 * sky_median;
    const double silhouette_dark = std::max(0.06, 3.0 * ground_p90);
    out.silhouette_ground = silhouette_ground;
    // Smooth and not vegetation; sky-like when also not a silhouette (unless `dark_ok`).
    const auto sky_like = [&](int c, int r, bool dark_ok = false) {
        const float* p = colour.pixel(c, r);
        const float lum = lum_of(p);
        if (silhouette_ground) return lum >= silhouette_dark && !green(c, r);
        const float mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
        const bool white = lum > 0.6f && mx - mn < 0.2f * mx;
        if (texture.at(c, r, 0) >= (white ? tau_white : tau)) return false;
        if (lum < dark && !dark_ok) return false;  // silhouette
        return !green(c, r);                       // vegetation
    };
    // Cells a walk crosses without their counting toward the run that ends it (nor extending
    // the sky by themselves): bright, near-neutral cells (chroma under 30 %; lit cumulus is
    // yellowish white at a low sun), the textured sunlit tops of cumulus that stopped the
    // sweep. A walk still needs sky-like cells past them to go on.
    const auto bright_cloud = [&](int c, int r) {
        const float* p = colour.pixel(c, r);
        const float mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
        return lum_of(p) > bright && mx - mn < 0.3f * mx && !green(c, r);
    };
    // Over cloud, textured runs (the thick soft edges of dark cumulus, their lit tops) never
    // end a walk; vegetation does, and the limits below (a shore, a trusted straight
    // horizon) still hold.
    const int gap = cloud_below ? ch : std::max(2, int(std::lround(s.extend_gap * ch)));
    // One column's walk from its border down to `limit(c)` (exclusive): the row after the
    // last sky-like cell. `crossed` receives the middle rows of the textured runs crossed.
    // A dark cell is no silhouette when the walk reached it through smooth cells whose
    // luminance changed gradually (a storm deck darkening away from the light): a land
    // silhouette meets the sky at an edge, a step of luminance. The chain of such cells
    // starts at the cell above the border and survives a textured run crossed (mammatus, a
    // wire) when the luminance after it is within 0.05 of that before it.
    // An outline (file comment): a crossed run darker than the cells on both sides of it by
    // kOutline, with another chromaticity beyond it (by more than kSameColour). Not over cloud
    // ground nor a silhouette photo, whose walks follow their own rules.
    const auto outline = [&](const float* before, float run_min, const float* after) {
        if (cloud_below || silhouette_ground) return false;
        if (run_min > std::min(lum_of(before), lum_of(after)) - kOutline) return false;
        // Chromaticity, brightness aside: (R - B) and (G - (R + B) / 2) over the luminance.
        const auto warm = [&](const float* p) { return (p[0] - p[2]) / (lum_of(p) + 0.05f); };
        const auto green_cast = [&](const float* p) { return (p[1] - 0.5f * (p[0] + p[2])) / (lum_of(p) + 0.05f); };
        return std::max(std::fabs(warm(before) - warm(after)), std::fabs(green_cast(before) - green_cast(after))) >
               kSameColour;
    };
    const auto walk = [&](int c, int from, int limit, std::vector<int>* crossed, bool outlines = true) {
        const int r0 = std::max(0, from);
        int last = r0 - 1, run = 0;
        bool chain = r0 > 0;
        float chain_lum = r0 > 0 ? lum_of(colour.pixel(c, r0 - 1)) : 0.0f;
        const float* before = r0 > 0 ? colour.pixel(c, r0 - 1) : nullptr;
        float run_min = 1e9f;
        for (int r = r0; r < limit; ++r) {
            const float* p = colour.pixel(c, r);
            const float lum = lum_of(p);
            const bool gradual = chain && std::fabs(lum - chain_lum) <= (run > 0 ? 0.05f : 0.02f);
            if (sky_like(c, r, gradual)) {
                if (outlines && run > 0 && last < r0 && before && outline(before, run_min, p)) break;
                if (run > 0 && last >= r0 && crossed) crossed->push_back(r - (run + 1) / 2);
                last = r;
                run = 0;
                run_min = 1e9f;
                chain = true;
                chain_lum = lum;
                before = p;
            } else {
                run_min = std::min(run_min, lum);
                if (!bright_cloud(c, r) && ++run > gap) break;
                if (cloud_below && green(c, r)) break;  // vegetation is never cloud
            }
        }
        return last + 1;
    };

    // Pass 1, no limit and no outline rule: where are the thin textured lines the walks
    // cross (a shore among them), and where do the walks stop?
    std::vector<std::vector<int>> crossings(static_cast<std::size_t>(cw)), stops(static_cast<std::size_t>(cw));
    for (int c = 0; c < cw; ++c) {
        const int stop = walk(c, 0, ch, &crossings[std::size_t(c)], false);
        if (stop < ch) stops[std::size_t(c)].push_back(stop);
    }

    // A straight line crossed by many columns is a shore or the sea's horizon with water
    // below, as smooth as a cloud and never sky: Hough votes over slopes within the
    // horizon's roll limit (one vote per column and line, +-1 cell), intercept at the
    // centre column.
    // Near level only (10 degrees at most): a tilted straight line crossed by smooth sky on
    // both sides is more often a cable or a contrail than a shore.
    const double max_slope = std::tan(std::min(max_roll_deg, 10.0) * std::numbers::pi / 180.0);
    const int slopes = 1 + 2 * int(std::ceil(max_slope * cw / 2.0));  // 2 cells per step over the width
    const auto slope_of = [&](int k) { return slopes > 1 ? max_slope * (2.0 * k / (slopes - 1) - 1.0) : 0.0; };
    // The best-supported line through the given rows (index slope * (ch + 2) + intercept, -1
    // if none has barrier_support of the columns) and its votes. Not in the top 5 % of the
    // image: a frame line or a scan edge is crossed everywhere.
    const auto best_line = [&](const std::vector<std::vector<int>>& rows, int& support) {
        std::vector<int> votes(std::size_t(slopes) * std::size_t(ch + 2), 0), stamp(votes.size(), -1);
        for (int c = 0; c < cw; ++c)
            for (int r : rows[std::size_t(c)])
                for (int k = 0; k < slopes; ++k) {
                    const int b = int(std::lround(r - slope_of(k) * (c - 0.5 * cw)));
                    for (int d = -1; d <= 1; ++d) {
                        if (b + d < 0 || b + d >= ch) continue;
                        const std::size_t i = std::size_t(k) * (ch + 2) + std::size_t(b + d);
                        if (stamp[i] != c) {
                            stamp[i] = c;
                            ++votes[i];
                        }
                    }
                }
        int best = -1;
        for (std::size_t i = 0; i < votes.size(); ++i)
            if (int(i % std::size_t(ch + 2)) >= ch / 20 && votes[i] >= s.barrier_support * cw &&
                (best < 0 || votes[i] > votes[std::size_t(best)]))
                best = int(i);
        support = best >= 0 ? votes[std::size_t(best)] : 0;
        return best;
    };
    // Row of line `best` in cell column c, minus one (the last row that may be sky).
    const auto line_row = [&](int best, int c) {
        const double a = slope_of(best / (ch + 2));
        const int b = best % (ch + 2);
        return std::clamp(int(std::lround(b + a * (c - 0.5 * cw))) - 1, 0, ch);
    };
    // The sweep's sky below a line is a reflection when it reaches deep: an eighth of the
    // height, in 5 % of the columns or more. (A level ridge of haze is crossed the same way;
    // the sun's glare dipping a little below it is no lake.)
    const auto reflected = [&](int best) {
        int deep = 0;
        for (int c = 0; c < cw; ++c) deep += cell_border[std::size_t(c)] > line_row(best, c) + ch / 8;
        return deep >= 0.05 * cw;
    };
    int support = 0;
    int best = best_line(crossings, support);
    bool cut = best >= 0 && reflected(best);
    // Where no line is crossed, a level line where 40 % of the walks stop is a shore too when
    // the sweep's sky reaches deep below it: a horizon band of distant trees and their
    // reflection, textured over more than the gap at a small size (a twilight lake at 640 px
    // wide), whose sweep ran through it where the blue reset hid its gradients. Without a
    // reflection below it, such a line is only where the ground begins and is not used.
    if (best < 0) {
        int stop_support = 0;
        const int stop_line = best_line(stops, stop_support);
        if (stop_line >= 0 && reflected(stop_line)) {
            best = stop_line;
            support = stop_support;
            cut = true;
        }
    }
    // A horizon the sweep's border gives with confidence also ends every walk: tidal flats,
    // beaches and a bay at dusk are as smooth as cloud.
    std::vector<int> limit(static_cast<std::size_t>(cw), ch);
    // A skyline over ground that is cloud is a cloud bank's top edge: not trusted; nor over
    // a silhouette, whose darkness bounds the walks (the skyline is where a textured deck
    // stopped the sweep).
    if (horizon_trusted(border, horizon, h) &&
        !((cloud_below || silhouette_ground) && horizon.method == "skyline")) {
        const double t = horizon.theta_deg * std::numbers::pi / 180.0;
        for (int c = 0; c < cw; ++c) {
            const double x = (c + 0.5) * f;
            const double y = 0.5 * h + (horizon.rho_px + std::sin(t) * (x - 0.5 * w)) / std::cos(t);
            limit[std::size_t(c)] = std::clamp(int(std::floor(y / f)), 0, ch);
        }
    }
    std::vector<int> shore(static_cast<std::size_t>(cw), ch);
    if (best >= 0) {
        for (int c = 0; c < cw; ++c) {
            shore[std::size_t(c)] = line_row(best, c);
            limit[std::size_t(c)] = std::min(limit[std::size_t(c)], shore[std::size_t(c)]);
        }
        out.barrier_votes = support;
    }

    // Pass 2 within the barrier; a median over 2 % of the width (at least 5 cells) so that a
    // single column walking deep (a smooth pole, a gap in a cloud's edge) is not a sky.
    // A walk that reaches the bottom of the image found no ground under its "sky": smooth
    // dark land or a blurred foreground. Such columns keep their border unless most of the
    // columns do it (a photo of sky only).
    if (best >= 0) out.barrier.assign(std::size_t(w), h);
    std::vector<int> ext(static_cast<std::size_t>(cw));
    int open_columns = 0;
    for (int c = 0; c < cw; ++c) {
        ext[std::size_t(c)] = walk(c, cell_border[std::size_t(c)], limit[std::size_t(c)], nullptr);
        open_columns += ext[std::size_t(c)] >= ch;
    }
    if (open_columns < 0.7 * cw)
        for (int c = 0; c < cw; ++c)
            if (ext[std::size_t(c)] >= ch) ext[std::size_t(c)] = cell_border[std::size_t(c)];
    // Cloud below, and most walks found no ground under it: a photo of sky only. The columns
    // that a lit, saturated cloud top stopped are sky as well.
    if (cloud_below && open_columns >= 0.7 * cw) std::fill(ext.begin(), ext.end(), ch);
    const int half = std::max(2, cw / 100);
    std::vector<int> window, depth(static_cast<std::size_t>(cw));
    for (int c = 0; c < cw; ++c) {
        window.assign(ext.begin() + std::max(0, c - half), ext.begin() + std::min(cw, c + half + 1));
        std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
        depth[std::size_t(c)] = std::max(window[window.size() / 2], cell_border[std::size_t(c)]);
    }
    // Dips: a dark cloud stops some walks while the columns on both sides walk on, which
    // leaves blocks of "ground" hanging in the sky. Within `span` cells (5 % of the width)
    // on each side, the deepest column whose depth its walk found (deeper than its sweep
    // border: a tower or a tree between two stretches of the sweep's own sky is no dip,
    // nor a column whose sweep stopped higher than the sides' did) bounds the dip. The dip
    // is filled toward the shallower of the two sides (a 1-D closing), down to its last
    // sky-like cell, when none of the cells it adds is vegetation and at most a quarter
    // are as textured as the ground; the column then walks on.
    const int span = std::max(3, int(std::lround(0.05 * cw)));
    std::vector<int> filled = depth;
    for (int c = 0; c < cw; ++c) {
        int left = -1, right = -1, left_top = ch, right_top = ch;
        for (int d = 1; d <= span; ++d) {
            const int a = c - d, b = c + d;
            if (a >= 0 && depth[std::size_t(a)] > cell_border[std::size_t(a)] + 1 && depth[std::size_t(a)] > left) {
                left = depth[std::size_t(a)];
                left_top = cell_border[std::size_t(a)];
            }
            if (b < cw && depth[std::size_t(b)] > cell_border[std::size_t(b)] + 1 && depth[std::size_t(b)] > right) {
                right = depth[std::size_t(b)];
                right_top = cell_border[std::size_t(b)];
            }
        }
        // A column whose sweep stopped well above where the sides' sweeps stopped holds an
        // object standing in the sky (a tower's top), not a cloud that the sides' walks
        // passed: 2 % of the height.
        if (cell_border[std::size_t(c)] + gap < std::min(left_top, right_top)) continue;
        const int to = std::min({left, right, limit[std::size_t(c)]});
        const int from = depth[std::size_t(c)];
        // The deepest side may stand lower than this column's own ground (a sloping
        // skyline): the fill ends at its last sky-like cell.
        int end = to;
        while (end > from && !sky_like(c, end - 1)) --end;
        if (end <= from) continue;
        int rough = 0;
        bool vegetation = false;
        for (int r = from; r < end && !vegetation; ++r) {
            vegetation = green(c, r);
            rough += texture.at(c, r, 0) >= t_ground;
        }
        if (vegetation || 4 * rough > end - from) continue;
        // ... or the shallower side stands higher than this column's ground: walk on.
        const int on = walk(c, end, limit[std::size_t(c)], nullptr);
        filled[std::size_t(c)] = on >= ch && open_columns < 0.7 * cw ? end : std::max(end, on);
    }
    // Strips at the frame's sides: columns with (nearly) no sky, at most a gap deep (a dark
    // storm deck in the corner), beside a column that walked deeper have no side beyond
    // them to close a dip. A strip of at most a tenth of the width is filled to its
    // neighbour's depth when the two meet without a seam: in 90 % of the rows between, the
    // strip's cell next to the neighbour is smooth, not vegetation, and within 0.02 of the
    // neighbour's luminance. A tree or a wall at the side meets the sky at an edge.
    const auto seamless = [&](int c, int next, int from, int to) {
        int ok = 0;
        for (int r = from; r < to; ++r)
            ok += sky_like(c, r, true) &&
                  std::fabs(lum_of(colour.pixel(c, r)) - lum_of(colour.pixel(next, r))) <= 0.02f;
        return to > from && 10 * ok >= 9 * (to - from);
    };
    for (const bool left : {true, false}) {
        int k = 0;  // strip width: columns from the side with at most a gap of sky
        while (k < cw && filled[std::size_t(left ? k : cw - 1 - k)] <= gap) ++k;
        if (k == 0 || k > cw / 10 || k >= cw) continue;
        const int next = left ? k : cw - 1 - k;
        const int inner = left ? k - 1 : cw - k;
        const int to = std::min(filled[std::size_t(next)], limit[std::size_t(inner)]);
        if (!seamless(inner, next, filled[std::size_t(inner)], to)) continue;
        for (int i = 0; i < k; ++i) {
            const int c = left ? i : cw - 1 - i;
            filled[std::size_t(c)] = std::max(filled[std::size_t(c)], std::min(to, limit[std::size_t(c)]));
        }
    }
    for (int c = 0; c < cw; ++c) {
        const int e = filled[std::size_t(c)];
        for (int x = c * f; x < std::min(w, c * f + f); ++x) {
            int& row = out.rows[std::size_t(x)];
            const int nb = std::min(h, e * f);
            if (nb > row) {
                out.extended_px += nb - row;
                row = nb;
            }
            // The sweep's own sky below the shore (a reflection) is cut back to it.
            if (best >= 0) {
                const int line = std::min(h, (shore[std::size_t(c)] + 1) * f);
                out.barrier[std::size_t(x)] = line;
                if (cut && row > line) {
                    out.cut_px += row - line;
                    row = line;
                }
            }
        }
    }
    if (out.extended_px > 0) out.found = true;
    return out;
}

}  // namespace sunshift::analysis
