// The photo sun's lens-flare ghosts on the ground (include/sunshift/analysis/analyze.h).
//
// Light from a bright source that reflects off two lens surfaces before reaching the sensor
// forms "ghosts": out-of-focus images of the aperture, coloured by the coatings, centred on
// the line through the source and the optical centre (for a centred, rotationally symmetric
// lens; the image centre stands in for the optical centre). They are light added to the
// scene: the ground under a ghost keeps its texture and gains a nearly constant colour. That
// is what is searched for, along that line only:
//
//   for discs of radius r at points P(t) = S + t (C - S), t in [0.15, 2.6] (S the sun, C the
//   image centre; t = 2 is the mirror point), up to 4 % of the diagonal across the line, with the mean colour m_in of the box of
//   half-side 0.7 r inside the disc and m_out of the square ring between 1.2 r and 1.8 r,
//     o = m_in - m_out            (the added light; all channels > -0.2 max(o): additive;
//                                  max - min of o at least 0.25 max(o): coloured)
//     score = |o| sin(angle(o, m_out)) / (sigma_out + 0.03 Y_out + 0.002)
//   sigma_out the ring's luminance standard deviation (its texture). The sine keeps only
//   light of another colour than the ground's: a sunlit patch of the same hue is light
//   of the scene, not of the lens. The inside must also stand out, in that colour, from
//   each of the ring's four sides (a disc, not a light edge passing one side). Boxes with
//   more than 20 % sky, or over the sun's disc, are not tested (the glare layer takes the
//   sun's own halo; the sky is replaced). A ghost need not be flat: a strong one has a hot
//   core, so the inside's texture is no test.
//
// The best candidates that do not overlap (or nest, one at least 2.5 times the other) above
// min_ghost_score are kept, at most six, each refined by a small search around it. Their
// light is then measured per ring of r / 8 out to 2 r and per sector of 45 degrees: the
// median over the cell's ground pixels of the excess over the mean of the ring 2-2.6 r,
// clamped to >= 0 and made non-increasing outward (so the ground's own variations do not
// print as rings), tapered to 0 from 1.5 r to 2 r. Medians of cells keep the ground's
// texture out of it: what is taken off later is the ghost's smooth light only. The search
// runs on a copy reduced to at most 640 pixels on its long side (ghosts are at least 0.6 %
// of the diagonal across), the measuring on the photo itself, around each ghost.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <sunshift/analysis/analyze.h>

#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

constexpr int kMaxSide = 640;
constexpr int kMaxGhosts = 6;

// The sector of direction (dx, dy): sector 0 centred on +x, counted towards +y.
int sector_of(double dx, double dy) {
    constexpr int n = FlareGhost::kGhostSectors;
    const double turns = std::atan2(dy, dx) / (2.0 * std::numbers::pi) + 0.5 / n;
    const int s = int(std::floor((turns - std::floor(turns)) * n));
    return std::clamp(s, 0, n - 1);
}

// Summed-area tables of r, g, b, Y, Y^2 and the sky alpha on the reduced image.
class BoxStats {
public:
    static constexpr int kChannels = 6;
    BoxStats(const ImageF& rgb, const ImageF& alpha) : m_w(rgb.width()), m_h(rgb.height()) {
        m_sum.assign(std::size_t(m_w + 1) * std::size_t(m_h + 1) * kChannels, 0.0);
        for (int y = 0; y < m_h; ++y) {
            double row[kChannels] = {};
            for (int x = 0; x < m_w; ++x) {
                const float* p = rgb.pixel(x, y);
                const double lum = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
                const double v[kChannels] = {p[0], p[1], p[2], lum, lum * lum, alpha.empty() ? 0.0 : alpha.at(x, y, 0)};
                for (int c = 0; c < kChannels; ++c) {
                    row[c] += v[c];
                    at(x + 1, y + 1)[c] = at(x + 1, y)[c] + row[c];
                }
            }
        }
    }
    int width() const { return m_w; }
    int height() const { return m_h; }
    // Sums over pixels [x0, x1) x [y0, y1), clamped to the image; returns the pixel count.
    double box(double fx0, double fy0, double fx1, double fy1, double out[kChannels]) const {
        const int x0 = std::clamp(int(std::lround(fx0)), 0, m_w), x1 = std::clamp(int(std::lround(fx1)), 0, m_w);
        const int y0 = std::clamp(int(std::lround(fy0)), 0, m_h), y1 = std::clamp(int(std::lround(fy1)), 0, m_h);
        for (int c = 0; c < kChannels; ++c)
            out[c] = at(x1, y1)[c] - at(x0, y1)[c] - at(x1, y0)[c] + at(x0, y0)[c];
        return double(std::max(0, x1 - x0)) * double(std::max(0, y1 - y0));
    }

private:
    double* at(int x, int y) { return &m_sum[(std::size_t(y) * std::size_t(m_w + 1) + std::size_t(x)) * kChannels]; }
    const double* at(int x, int y) const {
        return &m_sum[(std::size_t(y) * std::size_t(m_w + 1) + std::size_t(x)) * kChannels];
    }
    int m_w, m_h;
    std::vector<double> m_sum;
};

struct Candidate {
    double x = 0, y = 0, r = 0, score = 0;
};

// The score of a disc at (x, y) of radius r (reduced pixels), 0 when it is not testable or
// not ghost-like (see the file comment).
double score_at(const BoxStats& st, double x, double y, double r) {
    const double a = 0.7 * r, b0 = 1.2 * r, b1 = 1.8 * r;
    if (x - b1 < 0 || y - b1 < 0 || x + b1 > st.width() || y + b1 > st.height()) return 0.0;
    double in[BoxStats::kChannels], outer[BoxStats::kChannels], inner[BoxStats::kChannels];
    const double n_in = st.box(x - a, y - a, x + a, y + a, in);
    const double n_outer = st.box(x - b1, y - b1, x + b1, y + b1, outer);
    const double n_inner = st.box(x - b0, y - b0, x + b0, y + b0, inner);
    const double n_ring = n_outer - n_inner;
    if (n_in < 4 || n_ring < 8) return 0.0;
    if (outer[5] / n_outer > 0.2) return 0.0;  // sky: replaced by the render anyway
    double m_in[5], m_out[5];
    for (int c = 0; c < 5; ++c) {
        m_in[c] = in[c] / n_in;
        m_out[c] = (outer[c] - inner[c]) / n_ring;
    }
    const double sigma_out = std::sqrt(std::max(0.0, m_out[4] - m_out[3] * m_out[3]));
    const double o[3] = {m_in[0] - m_out[0], m_in[1] - m_out[1], m_in[2] - m_out[2]};
    const double o_max = std::max({o[0], o[1], o[2]});
    if (o_max <= 0.0 || std::min({o[0], o[1], o[2]}) < -0.2 * o_max) return 0.0;
    // The coatings colour a ghost (green, magenta, amber): grey or white added light is a
    // bright object (snow, a wall, a cloud's reflection), not a reflection in the lens.
    if (o_max - std::min({o[0], o[1], o[2]}) < 0.25 * o_max) return 0.0;
    // Brighter in the ghost's colour than each side of the ring (left, right, above, below):
    // a ghost is a disc; a light edge (a road, a shore) passes by one side only.
    const double side[4][4] = {{x - b1, y - b1, x - b0, y + b1}, {x + b0, y - b1, x + b1, y + b1},
                               {x - b0, y - b1, x + b0, y - b0}, {x - b0, y + b0, x + b0, y + b1}};
    for (const auto& q : side) {
        double sum[BoxStats::kChannels];
        const double n = st.box(q[0], q[1], q[2], q[3], sum);
        if (n < 2) return 0.0;
        double along = 0.0;
        for (int c = 0; c < 3; ++c) along += (m_in[c] - sum[c] / n) * o[c];
        if (along <= 0.25 * (o[0] * o[0] + o[1] * o[1] + o[2] * o[2])) return 0.0;
    }
    // sin of the angle between o and the ring's colour.
    const double oo = o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
    const double gg = m_out[0] * m_out[0] + m_out[1] * m_out[1] + m_out[2] * m_out[2];
    if (oo <= 0.0 || gg <= 0.0) return 0.0;
    const double dot = o[0] * m_out[0] + o[1] * m_out[1] + o[2] * m_out[2];
    const double sin2 = std::max(0.0, 1.0 - dot * dot / (oo * gg));
    return std::sqrt(oo) * std::sqrt(sin2) / (sigma_out + 0.03 * m_out[3] + 0.002);
}

bool compatible(const Candidate& a, const Candidate& b) {
    const double d = std::hypot(a.x - b.x, a.y - b.y);
    if (d >= a.r + b.r) return true;                            // apart
    const double big = std::max(a.r, b.r), small = std::min(a.r, b.r);
    return big >= 2.5 * small && d + small <= big;              // one inside the other
}

// The ghost's light (file comment) per ring and sector, in units of its radius (so it holds
// at any scale); `c` in pixels of `img`.
std::vector<float> measure_profile(const ImageF& img, const ImageF& alpha, const Candidate& c) {
    constexpr int kRings = FlareGhost::kGhostRings, kSectors = FlareGhost::kGhostSectors;
    const double step = FlareGhost::kGhostRingStep * c.r, reach = kRings * step;
    const double bg0 = reach, bg1 = reach + 0.6 * c.r;
    std::vector<std::array<std::vector<float>, 3>> cell(std::size_t(kRings) * kSectors);
    double bg[3] = {0, 0, 0};
    double bg_n = 0;
    const int x0 = std::max(0, int(c.x - bg1)), x1 = std::min(img.width(), int(c.x + bg1) + 1);
    const int y0 = std::max(0, int(c.y - bg1)), y1 = std::min(img.height(), int(c.y + bg1) + 1);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            if (!alpha.empty() && alpha.at(x, y, 0) > 0.5f) continue;  // ground only
            const double dx = x + 0.5 - c.x, dy = y + 0.5 - c.y, d = std::hypot(dx, dy);
            const float* p = img.pixel(x, y);
            if (d >= bg0 && d < bg1) {
                for (int k = 0; k < 3; ++k) bg[k] += p[k];
                bg_n += 1;
            } else if (d < reach) {
                const int ring = std::min(kRings - 1, int(d / step));
                const int sector = sector_of(dx, dy);
                for (int k = 0; k < 3; ++k) cell[std::size_t(ring * kSectors + sector)][std::size_t(k)].push_back(p[k]);
            }
        }
    std::vector<float> profile(FlareGhost::profile_size(), 0.0f);
    if (bg_n < 8) return profile;
    for (int sector = 0; sector < kSectors; ++sector)
        for (int k = 0; k < 3; ++k) {
            const double b = bg[k] / bg_n;
            // Medians; an empty cell (the innermost, few pixels) takes the next ring's value
            // outward, or the previous one's inward.
            float raw[kRings];
            int first = -1;
            for (int ring = 0; ring < kRings; ++ring) {
                std::vector<float>& v = cell[std::size_t(ring * kSectors + sector)][std::size_t(k)];
                raw[ring] = -1.0f;
                if (v.empty()) continue;
                std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
                raw[ring] = std::max(0.0f, float(v[v.size() / 2] - b));
                if (first < 0) first = ring;
            }
            if (first < 0) continue;
            float prev = raw[first];
            for (int ring = 0; ring < kRings; ++ring) {
                const float value = raw[ring] < 0.0f ? prev : std::min(raw[ring], prev);
                prev = value;
                // Tapered from 1.5 r to 0 at the last ring.
                const double rc = (ring + 0.5) * step;
                const double u = std::clamp((reach - step - rc) / (reach - step - 1.5 * c.r), 0.0, 1.0);
                profile[std::size_t((ring * kSectors + sector) * 3 + k)] = value * float(u * u * (3.0 - 2.0 * u));
            }
            profile[std::size_t(((kRings - 1) * kSectors + sector) * 3 + k)] = 0.0f;
        }
    return profile;
}

}  // namespace

std::vector<FlareGhost> detect_flare_ghosts(const ImageF& linear, const ImageF& sky_alpha, const SunObservation& sun,
                                            const SunSettings& settings, const ExecContext& ctx) {
    std::vector<FlareGhost> ghosts;
    // Only a clipped sun: ghosts are reflections of a few tenths of a percent of the source,
    // visible over the ground only when the source is far beyond the sensor's range.
    if (!settings.ghosts || !sun.present || !sun.clipped || linear.empty()) return ghosts;
    const int W = linear.width(), H = linear.height();
    const double diag = std::hypot(double(W), double(H));
    const double cx = 0.5 * W, cy = 0.5 * H;
    if (std::hypot(sun.x - cx, sun.y - cy) < 0.02 * diag) return ghosts;  // no axis
    const int k = std::max(1, (std::max(W, H) + kMaxSide - 1) / kMaxSide);
    const ImageF img = k > 1 ? imaging::downsample(linear, k, ctx) : linear;
    const ImageF alpha = sky_alpha.empty() ? ImageF() : (k > 1 ? imaging::downsample(sky_alpha, k, ctx) : sky_alpha);
    const BoxStats st(img, alpha);
    const double f = 1.0 / k;
    const double sx = sun.x * f, sy = sun.y * f, ccx = cx * f, ccy = cy * f, d_low = diag * f;
    // The sun's own disc and the clipped core around it: 1.2 sun radii, at least 2 % of the
    // diagonal. (The glare's smooth radial halo elsewhere cancels in the ring test: a linear
    // gradient has the same mean inside a box as in the square ring around it.)
    const double glare_r = std::max(1.2 * sun.radius_px * f, 0.02 * d_low);
    const double r_min = std::max(2.0, 0.006 * d_low), r_max = 0.08 * d_low;
    const double axis = std::hypot(ccx - sx, ccy - sy);
    std::vector<Candidate> cands;
    // Across the axis too, up to 4 % of the diagonal: the image centre is not exactly the
    // lens's axis (a crop, decentring), and the example's ghost sits 1 % off it.
    const double ux = (ccx - sx) / axis, uy = (ccy - sy) / axis;
    for (double r = r_min; r <= r_max; r *= 1.2) {
        const double dt = std::max(0.5, 0.4 * r) / axis;
        const double lat_step = std::max(0.5, 0.5 * r), lat_max = 0.04 * d_low;
        for (double t = 0.15; t <= 2.6; t += dt)
            for (double l = -lat_max; l <= lat_max + 1e-9; l += lat_step) {
                const double x = sx + t * (ccx - sx) - l * uy, y = sy + t * (ccy - sy) + l * ux;
                if (std::hypot(x - sx, y - sy) < glare_r + 1.8 * r) continue;
                const double s = score_at(st, x, y, r);
                if (s >= settings.min_ghost_score) cands.push_back({x, y, r, s});
            }
    }
    std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
        return a.score != b.score ? a.score > b.score : (a.r != b.r ? a.r < b.r : a.x < b.x);
    });
    std::vector<Candidate> kept;
    for (const Candidate& c0 : cands) {
        if (int(kept.size()) >= kMaxGhosts) break;
        // Refine: the best score within r / 2 of it, radius within a step.
        Candidate best = c0;
        for (double rr : {c0.r / 1.1, c0.r, c0.r * 1.1})
            for (int j = -2; j <= 2; ++j)
                for (int i = -2; i <= 2; ++i) {
                    const double x = c0.x + 0.25 * i * c0.r, y = c0.y + 0.25 * j * c0.r;
                    if (std::hypot(x - sx, y - sy) < glare_r + 1.8 * rr) continue;
                    const double s = score_at(st, x, y, rr);
                    if (s > best.score) best = {x, y, rr, s};
                }
        bool ok = true;
        for (const Candidate& q : kept) ok = ok && compatible(best, q) && compatible(c0, q);
        if (ok) kept.push_back(best);
    }
    for (const Candidate& c : kept) {
        FlareGhost g;
        g.x = c.x * k;
        g.y = c.y * k;
        g.radius_px = c.r * k;
        g.score = c.score;
        // Measured on the full-resolution photo (its crop around the ghost only).
        g.profile = measure_profile(linear, sky_alpha, Candidate{g.x, g.y, g.radius_px, c.score});
        ghosts.push_back(std::move(g));
    }
    return ghosts;
}

}  // namespace sunshift::analysis
