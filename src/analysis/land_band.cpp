// Distant land inside the sky joins the ground (beyond the paper).
//
// The paper's blue reset (sky_border.cpp) zeroes the gradient wherever blue exceeds 128 so
// that white cloud does not stop the sweep. Distant land under a bright hazy sky is blue too:
// airlight adds the sky's colour to it (Koschmieder: c = G t + S (1 - t)), and a far range
// with snow fields, a lake and a snow slope in front of it can all stay above 128 in blue.
// The sweep then runs through all of them to the first dark foreground rock, and the land
// is relit as sky (the bright-cloud mountain lake: range, lake and snow field, a fifth of
// the frame) or a grey range under overcast is (the autumn-trees mountain).
//
// What the reset forgets, the texture remembers: land keeps a pixel-scale gradient (rock,
// snow patches, forest), cloud interiors do not, and land under a bright sky is darker than
// it. On cells of f x f pixels (f ~ height / 400; cells.h: T the mean |dI/dx| + |dI/dy|,
// 8-bit units) with b the border's cell row:
//  - the photo must have a textured ground: T_ground (the median T of the bottom quarter
//    below the border) at least 6 and 3 times T_sky (the median above it); a smooth ground
//    (sea, snow, a silhouette) says nothing of what texture land has;
//  - a column's band starts at the first row r (from 4 % of the height down, and ending
//    above b) whose cell is textured (T > tau = T_sky + 0.25 (T_ground - T_sky), the
//    extension's own bound between the two) and darker than 0.85 times the mean luminance
//    of the 4 % of the height of sky above it, and whose next 3 % of the height is on
//    average textured (mean T > tau) and darker than 0.75 times that sky: a cloud's lit edge
//    is one textured row, a shaded cloud is smooth;
//  - it is a property of the skyline, so it must span the frame: after a median over 2.5 %
//    of the width on each side (0 unless half the window found one), a quarter of the width
//    must find it, and with the columns whose border already lies at its level (within
//    8 % of the height of the median cut: the sweep stopped on that land there) 60 %;
//  - the land runs on behind what hides it in places (a rain shower over the range, a
//    hazy stretch without texture): a gap of up to 30 % of the width between two such
//    columns takes the straight line between them, and one of up to 10 % at a frame edge the
//    nearest one's level; runs narrower than 10 % of the width are undone (a box of ground
//    in the sky, once relit); where the cut steps down, the lower side rises towards the
//    higher at one cell row per column (a flank, not a cliff: a hidden stretch bridged at a
//    nearer ridge beside a far range found would otherwise meet it at a box edge).
// The cut becomes the border and its barrier (the sky mask's refinement gives nothing below
// it back to the sky). It runs after the haze band (haze_band.cpp), which would otherwise
// lift each column of a flank to the far range's top on its own. The sweep's sky-only and silhouette cases (no split, or a black
// ground whose darkness bounds the sky) and a ground the extension took for cloud are left
// alone. On the shared photos it moves the bright-cloud lake (its range, lake and snow
// field), the autumn-trees mountain (its grey rock face) and a few rows of the lighthouse
// sea's skyline; nothing on the sky-only photos or the ground-truth sets. A view rolled by
// more than 20 degrees is left alone too (its columns cross the skyline at a slant; the
// level-based agreement and the gaps' lines assume a near-level one).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>

#include "analysis/cells.h"
#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr double kMinGroundTexture = 6.0;    // the ground's median texture, 8-bit units
constexpr double kMinTextureContrast = 3.0;  // ... over the sky's
constexpr double kBandTexture = 0.25;        // tau: of the way from the sky's texture to the ground's
constexpr double kReference = 0.04;          // rows of sky above a row that it is compared with
constexpr double kBand = 0.03;               // band height L, of the height
constexpr double kStartDark = 0.85;          // its first row darker than the sky above by this
constexpr double kBandDark = 0.75;           // and the band on average by this
constexpr double kMinFound = 0.25;           // columns that find the band, of the width
constexpr double kMinAgree = 0.6;            // ... together with those whose border is at its level
constexpr double kLevel = 0.08;              // ... within this of the height of the typical cut
constexpr double kMaxGap = 0.3;              // widest gap bridged between anchors
constexpr double kMinRun = 0.1;              // narrowest run of cut columns
constexpr double kMaxRollDeg = 20.0;         // the columns cross a skyline rolled more at a slant

inline float lum_of(const float* p) { return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]; }

}  // namespace

SkyBorder cut_land_band(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                        const SkySegmentSettings& s, const ExecContext& ctx) {
    SkyBorder out = border;
    const int W = display.width(), H = display.height();
    if (!s.land_band || !border.found || border.cloud_below || border.silhouette_ground || W < 8 || H < 32 ||
        int(border.rows.size()) != W || std::fabs(horizon.theta_deg) > kMaxRollDeg)
        return out;
    const int f = std::max(1, int(std::lround(H / 400.0)));
    ImageF texture, colour;
    detail::cell_texture_colour(display, f, ctx, texture, colour);
    const int w = texture.width(), h = texture.height();
    // Luminance over 3 x 3 cells, as the texture: a band's first row is judged by its
    // surroundings, not by the one snow patch or rock a cell may hold.
    ImageF lum(w, h, 1);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) lum.at(c, r, 0) = lum_of(colour.pixel(c, r));
    lum = imaging::box_filter(lum, 1, ctx);
    std::vector<int> b(std::size_t(w), h);
    for (int X = 0; X < W; ++X) {
        int& v = b[std::size_t(X / f)];
        v = std::min(v, border.rows[std::size_t(X)] / f);
    }
    std::vector<float> sky_t, ground_t;
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            if (r + 1 < b[std::size_t(c)]) sky_t.push_back(texture.at(c, r, 0));
            else if (r >= h - h / 4 && r >= b[std::size_t(c)]) ground_t.push_back(texture.at(c, r, 0));
        }
    const double t_sky = detail::median_of(sky_t), t_ground = detail::median_of(ground_t);
    if (t_ground < kMinGroundTexture || t_ground < kMinTextureContrast * t_sky) return out;
    const double tau = t_sky + kBandTexture * (t_ground - t_sky);
    const int R = std::max(2, int(std::lround(kReference * h))), L = std::max(3, int(std::lround(kBand * h)));

    // Per column: the first row that starts a band (0: none).
    std::vector<int> cut(std::size_t(w), 0);
    for (int c = 0; c < w; ++c) {
        const int bc = b[std::size_t(c)];
        double ref = 0.0;  // mean luminance of the R rows above r
        for (int r = 0; r < std::min(R, bc); ++r) ref += lum.at(c, r, 0) / R;
        for (int r = R; r + L <= bc; ++r) {
            if (texture.at(c, r, 0) > tau && lum.at(c, r, 0) < kStartDark * ref) {
                double mt = 0.0, ml = 0.0;
                for (int y = r; y < r + L; ++y) {
                    mt += texture.at(c, y, 0) / L;
                    ml += lum.at(c, y, 0) / L;
                }
                if (mt > tau && ml < kBandDark * ref) {
                    // Its top: up through the rows still darker than the sky by as much or
                    // as textured (a snow cap or patch on the skyline is as bright as the
                    // sky), by at most L.
                    int top = r;
                    while (top > std::max(R, r - L) &&
                           (lum.at(c, top - 1, 0) < kStartDark * ref || texture.at(c, top - 1, 0) > tau))
                        --top;
                    cut[std::size_t(c)] = top;
                    break;
                }
            }
            ref += (lum.at(c, r, 0) - lum.at(c, r - R, 0)) / R;
        }
    }

    // Coherence, as the haze band: the median of the columns within 2.5 % of the width
    // (0 unless half of them found one).
    const int reach = std::max(2, int(std::lround(0.025 * w)));
    std::vector<int> kept(std::size_t(w), 0), win, found_rows;
    for (int c = 0; c < w; ++c) {
        win.assign(cut.begin() + std::max(0, c - reach), cut.begin() + std::min(w, c + reach + 1));
        std::sort(win.begin(), win.end());
        const int zeros = int(std::count(win.begin(), win.end(), 0));
        if (2 * zeros > int(win.size())) continue;
        kept[std::size_t(c)] = win[std::size_t(zeros + (int(win.size()) - zeros) / 2)];
        found_rows.push_back(kept[std::size_t(c)]);
    }
    if (found_rows.size() < kMinFound * w) return out;
    std::nth_element(found_rows.begin(), found_rows.begin() + found_rows.size() / 2, found_rows.end());
    const int typical = found_rows[found_rows.size() / 2];
    // A column whose border already lies at the band's level (within 8 % of the height of
    // the typical cut) agrees with it: distant land stopped its sweep there.
    std::vector<int> anchor(kept);
    int agree = int(found_rows.size());
    for (int c = 0; c < w; ++c)
        if (kept[std::size_t(c)] == 0 && std::abs(b[std::size_t(c)] - typical) <= kLevel * h) {
            anchor[std::size_t(c)] = b[std::size_t(c)];
            ++agree;
        }
    if (agree < kMinAgree * w) return out;
    // The land runs on behind what hides it (a shower, a hazy stretch): a gap of up to 30 %
    // of the width between two anchors takes the line between them.
    // Each side's level is the median of its anchors within 2.5 % of the width (the column
    // next to a gap is half in it, through the 3 x 3 cells).
    const auto level = [&](int from, int to) {
        std::vector<float> v;
        for (int k = std::max(0, from); k < std::min(w, to); ++k)
            if (anchor[std::size_t(k)] > 0) v.push_back(float(anchor[std::size_t(k)]));
        return detail::median_of(std::move(v));
    };
    const int max_gap = int(kMaxGap * w), edge_gap = int(kMinRun * w);
    for (int c = 0; c < w;) {
        if (anchor[std::size_t(c)] > 0) { ++c; continue; }
        int end = c;
        while (end < w && anchor[std::size_t(end)] == 0) ++end;
        if (c > 0 && end < w && end - c <= max_gap) {
            const double a0 = level(c - reach, c), a1 = level(end, end + reach + 1);
            for (int k = c; k < end; ++k)
                kept[std::size_t(k)] = int(std::lround(a0 + (a1 - a0) * (k - c + 1) / double(end - c + 1)));
        } else if ((c == 0) != (end == w) && end - c <= edge_gap) {
            // ... and on to the frame's edge, level, over up to 10 % of the width.
            const double a = c == 0 ? level(end, end + reach + 1) : level(c - reach, c);
            std::fill(kept.begin() + c, kept.begin() + end, int(std::lround(a)));
        }
        c = end;
    }
    // A run of cut columns narrower than 10 % of the width is a block, not a skyline.
    detail::drop_short_runs(kept, std::max(2, int(std::lround(kMinRun * w))));
    // A skyline seen through haze has no vertical cliffs: where the cut steps down between
    // neighbours (its hidden stretch bridged at a nearer ridge beside a far range found), the
    // lower side rises towards the higher one at one cell row per column, a flank instead of
    // a box edge once relit.
    {
        const std::vector<int> level(kept);
        const int cone = std::max(2, int(std::lround(kMinRun * w)));
        for (int c = 0; c < w; ++c) {
            if (level[std::size_t(c)] == 0) continue;
            int best = level[std::size_t(c)];
            for (int k = std::max(0, c - cone); k <= std::min(w - 1, c + cone); ++k)
                if (level[std::size_t(k)] > 0) best = std::min(best, level[std::size_t(k)] + std::abs(k - c));
            kept[std::size_t(c)] = best;
        }
    }
    for (int X = 0; X < W; ++X) {
        const int k = kept[std::size_t(X / f)];
        if (k == 0) continue;
        const int row = std::min(out.rows[std::size_t(X)], k * f);
        out.land_px += out.rows[std::size_t(X)] - row;
        out.rows[std::size_t(X)] = row;
        if (out.barrier.empty()) out.barrier.assign(std::size_t(W), H);
        out.barrier[std::size_t(X)] = std::min(out.barrier[std::size_t(X)], row);
    }
    return out;
}

}  // namespace sunshift::analysis
