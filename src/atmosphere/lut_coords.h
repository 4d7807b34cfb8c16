// Texel <-> parameter mappings of the LUTs (Bruneton 2017, "precomputation" section), in
// texel-index space: a table of n texels stores f(x) for x = i / (n - 1), i = 0..n-1, so that
// the boundary values sit on texel centres and lookups never extrapolate.
//
// With H = sqrt(r_top^2 - r_bottom^2) (the horizontal ray from the ground to the top) and
// rho = sqrt(r^2 - r_bottom^2) (the distance to the horizon):
//  - r:    x_r = rho / H;
//  - mu (transmittance): x = (d - d_min) / (d_max - d_min), d the distance to the top,
//          d_min = r_top - r, d_max = rho + H;
//  - mu (scattering): two halves of n/2 texels; rays that hit the ground use the distance to
//          the ground between d_min = r - r_bottom and d_max = rho (horizon at index 0); the
//          others as the transmittance (horizon at the last index);
//  - mu_s: x = max(1 - a / A, 0) / (1 + a), a and A the distances from the ground to the top
//          along mu_s and along mu_s_min, normalised to [d_min, d_max] = [r_top - r_bottom, H];
//  - nu:   x = (nu + 1) / 2;
//  - irradiance: x_r = (r - r_bottom) / (r_top - r_bottom), x_mu_s = (mu_s + 1) / 2.
#pragma once

#include <algorithm>
#include <cmath>

#include <sunshift/atmosphere/model.h>

namespace sunshift::atmosphere::detail {

struct Geometry {
    double rb, rt, H;
    double A;  ///< normalised distance from the ground to the top along mu_s_min (mu_s map)
    explicit Geometry(const AtmosphereModel& m)
        : rb(m.bottom_radius), rt(m.top_radius),
          H(std::sqrt(m.top_radius * m.top_radius - m.bottom_radius * m.bottom_radius)) {
        const double D = max0(-rb * m.mu_s_min +
                                            safe_sqrt(rb * rb * (m.mu_s_min * m.mu_s_min - 1.0) + rt * rt));
        A = (D - (rt - rb)) / (H - (rt - rb));
    }
    /// From precomputed values (Sky keeps them), without the square roots.
    Geometry(const AtmosphereModel&, double rb_, double rt_, double H_, double A_)
        : rb(rb_), rt(rt_), H(H_), A(A_) {}
    double rho(double r) const { return safe_sqrt(r * r - rb * rb); }
    double r_from_rho(double rho) const { return std::sqrt(rho * rho + rb * rb); }
};

// ---- transmittance (r, mu) ----
[[gnu::always_inline]] inline void transmittance_index(const Geometry& g, double r, double mu, int w, int h, double& fx,
                                double& fy) {
    const double rho = g.rho(r);
    const double d = max0(-r * mu + safe_sqrt(r * r * (mu * mu - 1.0) + g.rt * g.rt));
    const double d_min = g.rt - r, d_max = rho + g.H;
    const double x_mu = d_max > d_min ? (d - d_min) / (d_max - d_min) : 0.0;
    fx = std::clamp(x_mu, 0.0, 1.0) * (w - 1);
    fy = std::clamp(rho / g.H, 0.0, 1.0) * (h - 1);
}
inline void transmittance_params(const Geometry& g, int i, int j, int w, int h, double& r,
                                 double& mu) {
    const double x_mu = double(i) / (w - 1), x_r = double(j) / (h - 1);
    const double rho = g.H * x_r;
    r = g.r_from_rho(rho);
    const double d_min = g.rt - r, d_max = rho + g.H;
    const double d = d_min + x_mu * (d_max - d_min);
    mu = d == 0.0 ? 1.0 : clamp_cosine((g.H * g.H - rho * rho - d * d) / (2.0 * r * d));
}

// ---- scattering (r, mu, mu_s, nu) ----
struct ScatteringSize {
    int r, mu, mu_s, nu;
};

inline double mu_s_to_x(const Geometry& g, const AtmosphereModel&, double mu_s) {
    const double d = max0(-g.rb * mu_s + safe_sqrt(g.rb * g.rb * (mu_s * mu_s - 1.0) + g.rt * g.rt));
    const double d_min = g.rt - g.rb, d_max = g.H;
    const double a = (d - d_min) / (d_max - d_min);
    const double A = g.A;
    return std::clamp(max0(1.0 - a / A) / (1.0 + a), 0.0, 1.0);
}

inline double x_to_mu_s(const Geometry& g, const AtmosphereModel&, double x) {
    const double d_min = g.rt - g.rb, d_max = g.H;
    const double A = g.A;
    const double a = (A - x * A) / (1.0 + x * A);
    const double d = d_min + (a < A ? a : A) * (d_max - d_min);
    return d == 0.0 ? 1.0 : clamp_cosine((g.H * g.H - d * d) / (2.0 * g.rb * d));
}

/// Continuous mu index within the full table (ground half [0, n/2-1], sky half [n/2, n-1]).
inline double mu_to_index(const Geometry& g, double r, double mu, bool ground, int n) {
    const int half = n / 2;
    const double rho = g.rho(r);
    const double disc = r * r * (mu * mu - 1.0) + g.rb * g.rb;
    if (ground) {
        const double d = -r * mu - safe_sqrt(disc);
        const double d_min = r - g.rb, d_max = rho;
        const double x = d_max == d_min ? 0.0 : std::clamp((d - d_min) / (d_max - d_min), 0.0, 1.0);
        return (half - 1) * (1.0 - x);
    }
    const double d = -r * mu + safe_sqrt(disc + g.H * g.H);
    const double d_min = g.rt - r, d_max = rho + g.H;
    const double x = std::clamp((d - d_min) / (d_max - d_min), 0.0, 1.0);
    return half + x * (half - 1);
}

inline void index_to_mu(const Geometry& g, double r, int j, int n, double& mu, bool& ground) {
    const int half = n / 2;
    const double rho = g.rho(r);
    if (j < half) {
        const double x = 1.0 - double(j) / (half - 1);
        const double d_min = r - g.rb, d_max = rho;
        const double d = d_min + x * (d_max - d_min);
        mu = d == 0.0 ? -1.0 : clamp_cosine(-(rho * rho + d * d) / (2.0 * r * d));
        ground = true;
    } else {
        const double x = double(j - half) / (half - 1);
        const double d_min = g.rt - r, d_max = rho + g.H;
        const double d = d_min + x * (d_max - d_min);
        mu = d == 0.0 ? 1.0 : clamp_cosine((g.H * g.H - rho * rho - d * d) / (2.0 * r * d));
        ground = false;
    }
}

/// The valid nu range for given mu and mu_s: nu = mu mu_s +- sqrt((1-mu^2)(1-mu_s^2)).
inline double clamp_nu(double nu, double mu, double mu_s) {
    const double s = std::sqrt(max0((1.0 - mu * mu) * (1.0 - mu_s * mu_s)));
    return std::clamp(nu, mu * mu_s - s, mu * mu_s + s);
}

/// Continuous indices and the flat offset of texel (ir, imu, imus, inu).
struct ScatteringIndex {
    double fr, fmu, fmu_s, fnu;
    int mu_lo, mu_hi;  ///< the half of the mu table the lookup stays in
};

inline ScatteringIndex scattering_index(const Geometry& g, const AtmosphereModel& m,
                                        const ScatteringSize& n, double r, double mu, double mu_s,
                                        double nu, bool ground) {
    ScatteringIndex s;
    s.fr = std::clamp(g.rho(r) / g.H, 0.0, 1.0) * (n.r - 1);
    s.fmu = mu_to_index(g, r, mu, ground, n.mu);
    s.mu_lo = ground ? 0 : n.mu / 2;
    s.mu_hi = ground ? n.mu / 2 - 1 : n.mu - 1;
    s.fmu_s = mu_s_to_x(g, m, mu_s) * (n.mu_s - 1);
    s.fnu = std::clamp((nu + 1.0) * 0.5, 0.0, 1.0) * (n.nu - 1);
    return s;
}

inline std::size_t scattering_offset(const ScatteringSize& n, int ir, int imu, int imus, int inu) {
    return ((std::size_t(ir) * n.mu + imu) * n.mu_s + imus) * n.nu + inu;
}

/// Split a continuous index clamped to [lo, hi] into the two neighbours and the weight of
/// the upper one.
template <class W>
inline void split_index(double f, int lo, int hi, int& i0, int& i1, W& t) {
    f = std::clamp(f, double(lo), double(hi));
    i0 = std::min(int(f), hi);
    i1 = std::min(i0 + 1, hi);
    t = W(f - i0);
}

/// The 16 corners (flat texel offsets) and weights of a 4D linear interpolation.
struct Corners4 {
    std::size_t offset[16];
    double weight[16];
};

inline Corners4 corners4(const ScatteringSize& n, const ScatteringIndex& s) {
    int r[2], m[2], ms[2], u[2];
    double tr, tm, ts, tu;
    split_index(s.fr, 0, n.r - 1, r[0], r[1], tr);
    split_index(s.fmu, s.mu_lo, s.mu_hi, m[0], m[1], tm);
    split_index(s.fmu_s, 0, n.mu_s - 1, ms[0], ms[1], ts);
    split_index(s.fnu, 0, n.nu - 1, u[0], u[1], tu);
    const double wr[2] = {1 - tr, tr}, wm[2] = {1 - tm, tm}, ws[2] = {1 - ts, ts}, wu[2] = {1 - tu, tu};
    Corners4 c;
    int k = 0;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            for (int e = 0; e < 2; ++e)
                for (int f = 0; f < 2; ++f, ++k) {
                    c.offset[k] = scattering_offset(n, r[a], m[b], ms[e], u[f]);
                    c.weight[k] = wr[a] * wm[b] * ws[e] * wu[f];
                }
    return c;
}

/// Linear interpolation of a C-channel 4D table at continuous indices.
template <int C, class Out>
inline void sample4(const float* table, const ScatteringSize& n, const ScatteringIndex& s, Out* out) {
    const Corners4 c = corners4(n, s);
    for (int ch = 0; ch < C; ++ch) out[ch] = Out(0);
    for (int k = 0; k < 16; ++k) {
        const Out w = Out(c.weight[k]);
        if (w == Out(0)) continue;
        const float* p = table + c.offset[k] * C;
        for (int ch = 0; ch < C; ++ch) out[ch] += w * Out(p[ch]);
    }
}

/// Two C-channel 4D tables sampled at the same point (one set of weights).
template <int C, class Out>
inline void sample4_pair(const float* a, const float* b, const ScatteringSize& n,
                         const ScatteringIndex& s, Out* out_a, Out* out_b) {
    const Corners4 c = corners4(n, s);
    for (int ch = 0; ch < C; ++ch) out_a[ch] = out_b[ch] = Out(0);
    for (int k = 0; k < 16; ++k) {
        const Out w = Out(c.weight[k]);
        if (w == Out(0)) continue;
        const std::size_t o = c.offset[k] * C;
        for (int ch = 0; ch < C; ++ch) {
            out_a[ch] += w * Out(a[o + std::size_t(ch)]);
            out_b[ch] += w * Out(b[o + std::size_t(ch)]);
        }
    }
}

/// Bilinear interpolation of a C-channel 2D table [y][x] at continuous indices.
template <int C, class Out>
[[gnu::always_inline]] inline void sample2(const float* table, int w, int h, double fx, double fy, Out* out) {
    fx = std::clamp(fx, 0.0, double(w - 1));
    fy = std::clamp(fy, 0.0, double(h - 1));
    const int x0 = std::min(int(fx), w - 1), y0 = std::min(int(fy), h - 1);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const Out tx = Out(fx - x0), ty = Out(fy - y0);
    const float* p00 = table + (std::size_t(y0) * w + x0) * C;
    const float* p10 = table + (std::size_t(y0) * w + x1) * C;
    const float* p01 = table + (std::size_t(y1) * w + x0) * C;
    const float* p11 = table + (std::size_t(y1) * w + x1) * C;
    for (int c = 0; c < C; ++c)
        out[c] = (Out(1) - ty) * ((Out(1) - tx) * Out(p00[c]) + tx * Out(p10[c])) +
                 ty * ((Out(1) - tx) * Out(p01[c]) + tx * Out(p11[c]));
}

// ---- irradiance (r, mu_s) ----
inline void irradiance_index(const Geometry& g, double r, double mu_s, int w, int h, double& fx,
                             double& fy) {
    fx = std::clamp((mu_s + 1.0) * 0.5, 0.0, 1.0) * (w - 1);
    fy = std::clamp((r - g.rb) / (g.rt - g.rb), 0.0, 1.0) * (h - 1);
}
inline void irradiance_params(const Geometry& g, int i, int j, int w, int h, double& r, double& mu_s) {
    mu_s = clamp_cosine(2.0 * double(i) / (w - 1) - 1.0);
    r = g.rb + double(j) / (h - 1) * (g.rt - g.rb);
}

}  // namespace sunshift::atmosphere::detail
