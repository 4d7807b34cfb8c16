// Cloud detection (paper 4.5): HYTA (Li, Lu & Yang 2011) and the soft cloud mask (5.2.1).
//
// HYTA works on display-encoded 8-bit values: lambda = B / R (R raised to 1 where it is 0),
// lambda_N = (lambda - 1) / (lambda + 1) in [-1, 254/256]. Clear sky is blue (lambda_N > 0),
// clouds are grey-white (lambda_N near 0). If std(lambda_N) over the sky is <= T_s = 0.03 the
// histogram is taken as unimodal (all clear or all overcast) and tau = 0.250; otherwise tau is
// the minimum cross-entropy threshold (Li & Lee 1993), unless that split is two shades of one
// blue (below) or one smooth gradient (a twilight sky, below). Clouds: sky pixels with
// lambda_N < tau.
//
// Soft mask: G = Gaussian(M) with a large sigma, band = G - M (positive just outside the
// clouds, negative just inside), soft = clamp(M + band * P, 0, 1) with P a seeded Perlin fBm
// in [0, 1], so the transition is neither a hard step nor a smooth blur. Multiplied by the
// soft sky alpha so no cloud reaches the foreground.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <sunshift/core/parallel.h>
#include <sunshift/core/quadratic_fit.h>
#include <sunshift/core/rng.h>

#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

inline double ratio_n(const float* p) {
    const double r = std::max(1.0, std::round(double(p[0]) * 255.0));
    const double b = std::round(double(p[2]) * 255.0);
    const double l = b / r;
    return (l - 1.0) / (l + 1.0);
}

// Perlin gradient noise (Perlin 2002 quintic fade) over one octave's lattice of unit
// gradients whose angles are counter-based hashes of (seed, octave, lattice point).
class GradientLattice {
public:
    GradientLattice(std::uint64_t seed, int octave, double cell, int width, int height)
        : m_cell(cell), m_nx(int(width / cell) + 2), m_ny(int(height / cell) + 2),
          m_g(std::size_t(m_nx) * m_ny * 2) {
        for (int j = 0; j < m_ny; ++j)
            for (int i = 0; i < m_nx; ++i) {
                Rng rng(hash_key(seed, StageId::cloud_mask_noise, i, j, std::uint32_t(octave), 0));
                const double a = 2.0 * std::numbers::pi * rng.uniform_double();
                m_g[2 * (std::size_t(j) * m_nx + i)] = std::cos(a);
                m_g[2 * (std::size_t(j) * m_nx + i) + 1] = std::sin(a);
            }
    }
    // Noise at pixel position (x, y); about [-0.7, 0.7].
    double operator()(double x, double y) const {
        const double u = x / m_cell, v = y / m_cell;
        const int i = std::min(int(u), m_nx - 2), j = std::min(int(v), m_ny - 2);
        const double fu = u - i, fv = v - j;
        const auto dot = [&](int di, int dj) {
            const double* g = &m_g[2 * (std::size_t(j + dj) * m_nx + (i + di))];
            return g[0] * (fu - di) + g[1] * (fv - dj);
        };
        const auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
        const double a = fade(fu), b = fade(fv);
        const double x0 = dot(0, 0) + a * (dot(1, 0) - dot(0, 0));
        const double x1 = dot(0, 1) + a * (dot(1, 1) - dot(0, 1));
        return x0 + b * (x1 - x0);
    }

private:
    double m_cell;
    int m_nx, m_ny;
    std::vector<double> m_g;
};

}  // namespace

int mce_threshold_bin(const std::vector<double>& hist) {
    // Gray level of bin i is i + 1 (positive, as the log needs). With m(t) = sum_{i<t} g h,
    // minimising the cross entropy sum g h log(g / mu) over both classes is minimising
    //   -m_lo log(mu_lo) - m_hi log(mu_hi)
    // (the sum g h log g does not depend on t).
    const int n = int(hist.size());
    double n_all = 0.0, m_all = 0.0;
    for (int i = 0; i < n; ++i) {
        n_all += hist[std::size_t(i)];
        m_all += (i + 1) * hist[std::size_t(i)];
    }
    int best = -1;
    double best_eta = 0.0, n_lo = 0.0, m_lo = 0.0;
    for (int t = 1; t < n; ++t) {
        n_lo += hist[std::size_t(t - 1)];
        m_lo += t * hist[std::size_t(t - 1)];
        const double n_hi = n_all - n_lo, m_hi = m_all - m_lo;
        if (n_lo <= 0.0 || n_hi <= 0.0) continue;
        const double eta = -m_lo * std::log(m_lo / n_lo) - m_hi * std::log(m_hi / n_hi);
        if (best < 0 || eta < best_eta) {
            best = t;
            best_eta = eta;
        }
    }
    return best < 0 ? n / 2 : best;
}

namespace {

// A quadratic surface fitted to lambda_N over the sky, on cells of about height / 200 pixels
// whose pixels are all sky, in coordinates (x, y) / height. `r2` is the share of lambda_N's
// variance it explains and `sigma` its residual's RMS; false when there are too few cells.
struct SkyFit {
    QuadraticFit3 fit;
    double r2 = 0.0, sigma = 0.0;
};

bool fit_sky_gradient(const ImageF& display, const ImageF& sky_mask, const ExecContext& ctx, SkyFit& out) {
    const int f = std::max(1, int(std::lround(display.height() / 200.0)));
    const ImageF cells = imaging::downsample(display, f, ctx);
    const ImageF sky = imaging::downsample(sky_mask, f, ctx);
    const int w = cells.width(), h = cells.height();
    const double scale = 1.0 / display.height();
    const auto centre = [&](int i) { return (i + 0.5) * f * scale; };
    struct Cell {
        double u, v, l;
    };
    std::vector<Cell> used;
    double sum = 0, sum2 = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (sky.at(x, y, 0) < 0.99f) continue;
            const Cell c{centre(x), centre(y), ratio_n(cells.pixel(x, y))};
            const float l[3] = {float(c.l), float(c.l), float(c.l)};
            out.fit.add(c.u, c.v, l);
            used.push_back(c);
            sum += c.l, sum2 += c.l * c.l;
        }
    const double n = double(used.size());
    if (n < 50 || !out.fit.solve()) return false;
    double res = 0;
    for (const Cell& c : used) {
        double e[3];
        out.fit.eval(c.u, c.v, e);
        res += (c.l - e[0]) * (c.l - e[0]);
    }
    const double tot = sum2 - sum * sum / n;
    out.r2 = tot > 0 ? 1.0 - res / tot : 1.0;
    out.sigma = std::sqrt(res / n);
    return true;
}

}  // namespace

CloudStats detect_clouds(const ImageF& display, const ImageF& sky_mask, const CloudSettings& s,
                         const ExecContext& ctx, ImageF& cloud_binary) {
    const int w = display.width(), h = display.height();
    CloudStats st;
    cloud_binary = ImageF(w, h, 1, 0.0f);
    const int bins = s.histogram_bins;
    struct Partial {
        double n = 0, sum = 0, sum2 = 0;
        std::vector<double> hist;
    };
    // Per-tile histograms and moments, combined in tile order (deterministic).
    const Partial total = deterministic_reduce(
        display.roi(), ctx, Partial{0, 0, 0, std::vector<double>(std::size_t(bins), 0.0)},
        [&](const Roi& r) {
            Partial p{0, 0, 0, std::vector<double>(std::size_t(bins), 0.0)};
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x) {
                    if (sky_mask.at(x, y, 0) < 0.5f) continue;
                    const double l = ratio_n(display.pixel(x, y));
                    p.n += 1;
                    p.sum += l;
                    p.sum2 += l * l;
                    const int b = std::clamp(int((l + 1.0) * 0.5 * bins), 0, bins - 1);
                    p.hist[std::size_t(b)] += 1;
                }
            return p;
        },
        [](Partial a, const Partial& b) {
            a.n += b.n;
            a.sum += b.sum;
            a.sum2 += b.sum2;
            for (std::size_t i = 0; i < a.hist.size(); ++i) a.hist[i] += b.hist[i];
            return a;
        });
    if (total.n < 1) {
        st.method = "none";
        return st;
    }
    const double mean = total.sum / total.n;
    st.ratio_std = std::sqrt(std::max(0.0, total.sum2 / total.n - mean * mean));
    if (s.threshold) {
        st.threshold = *s.threshold;
        st.method = "flag";
    } else if (st.ratio_std <= s.unimodal_std) {
        st.threshold = s.unimodal_tau;
        st.method = "unimodal";
    } else {
        const int k = mce_threshold_bin(total.hist);
        st.threshold = -1.0 + 2.0 * double(k) / bins;
        st.method = "mce";
        // Beyond HYTA: the MCE split of a sky with no cloud in it. Cloud is grey-white
        // (lambda_N near 0); when even the "cloud" class is blue on average (its mean lambda_N
        // above the unimodal tau) and the histogram is narrow (std at most blue_split_std;
        // white cumulus or cirrus on a deep blue sky spread it over 0.2 and more), it holds
        // two shades of one blue sky (a twilight fog lit unevenly: the shared fog dusk lake's
        // classes split at 0.43, half of its sky called cloud, relit as a disc of cloud in a
        // rendered sky), so the photo is taken as unimodal after all.
        double n_low = 0.0, s_low = 0.0;
        for (int b = 0; b < k; ++b) {
            const double centre = -1.0 + 2.0 * (b + 0.5) / bins;
            n_low += total.hist[std::size_t(b)];
            s_low += total.hist[std::size_t(b)] * centre;
        }
        st.cloud_class_mean = n_low > 0.0 ? s_low / n_low : -1.0;
        if (n_low > 0.0 && st.cloud_class_mean > s.unimodal_tau && st.ratio_std <= s.blue_split_std) {
            st.threshold = s.unimodal_tau;
            st.method = "unimodal_blue";
        }
    }
    // Beyond HYTA: a sky that is one smooth gradient. MCE splits any spread histogram, and a
    // twilight sky's lambda_N falls smoothly from the deep blue at the top to the pink belt at
    // the horizon: its lower half was "cloud", relit as a slab with the threshold's contour
    // for an edge. Clouds are structure a smooth surface cannot follow: when a quadratic in
    // (x, y) explains at least smooth_sky_r2 (0.97) of lambda_N's variance over the sky, the
    // only clouds are what lies below that surface by max(3 sigma, 0.05) (sigma its residual).
    // On the shared photos only the twilight lake is that smooth (0.990); next the example's
    // clear sunset (0.92), the fog lake (0.89) and the boats' sunset clouds (0.87); cumulus
    // and cirrus skies 0.25-0.75.
    SkyFit gradient;
    const bool fitted = st.method == "mce" && fit_sky_gradient(display, sky_mask, ctx, gradient);
    if (fitted) st.gradient_r2 = gradient.r2;
    if (fitted && gradient.r2 >= s.smooth_sky_r2) st.method = "smooth_gradient";
    const float tau = float(st.threshold);
    const bool smooth = st.method == "smooth_gradient";
    const double margin = std::max(3.0 * gradient.sigma, 0.05);
    const double scale = 1.0 / h;
    std::vector<std::int64_t> row_clouds(static_cast<std::size_t>(h), 0);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* c = cloud_binary.row(y);
            const float* m = sky_mask.row(y);
            const float* p = display.row(y);
            for (int x = 0; x < w; ++x) {
                if (m[x] < 0.5f) continue;
                const double l = ratio_n(p + 3 * x);
                double limit = tau;
                if (smooth) {
                    double e[3];
                    gradient.fit.eval((x + 0.5) * scale, (y + 0.5) * scale, e);
                    limit = e[0] - margin;
                }
                if (l < limit) {
                    c[x] = 1.0f;
                    ++row_clouds[std::size_t(y)];
                }
            }
        }
    });
    std::int64_t clouds = 0;
    for (std::int64_t c : row_clouds) clouds += c;
    st.cloud_fraction = double(clouds) / total.n;
    return st;
}

ImageF soft_cloud_mask(const ImageF& m, const ImageF& sky_alpha, const CloudSettings& s,
                       const ExecContext& ctx) {
    const int w = m.width(), h = m.height();
    const double diag = std::hypot(double(w), double(h));
    const ImageF g = imaging::gaussian_blur(m, s.blur_sigma * diag, ctx);
    std::vector<GradientLattice> octaves;
    const double cell0 = std::max(2.0, s.noise_scale * diag);
    for (int o = 0; o < s.noise_octaves; ++o)
        octaves.emplace_back(ctx.seed(), o, std::max(1.0, cell0 / double(1 << o)), w, h);
    double norm = 0.0;
    for (int o = 0; o < s.noise_octaves; ++o) norm += 1.0 / double(1 << o);
    ImageF out(w, h, 1);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const float mv = m.row(y)[x];
                const float band = g.row(y)[x] - mv;
                float v = mv;
                if (std::fabs(band) > 1e-4f) {
                    double n = 0.0;
                    for (int o = 0; o < s.noise_octaves; ++o)
                        n += octaves[std::size_t(o)](x + 0.5, y + 0.5) / double(1 << o);
                    const double p = std::clamp(0.5 + 0.5 * (n / norm) / 0.5, 0.0, 1.0);
                    v = float(mv + band * p);
                }
                out.row(y)[x] = std::clamp(v, 0.0f, 1.0f) * sky_alpha.row(y)[x];
            }
    });
    return out;
}

}  // namespace sunshift::analysis
