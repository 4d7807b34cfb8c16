// Precomputation of the atmosphere LUTs on the CPU (Bruneton 2017, "precomputation"), in 16
// spectral bands, parallel over texels with the tiled executor.
//
// Order of work (each step reads only the results of earlier steps, so every texel is a
// pure function of the settings and the result is the same for any thread count):
//   1. transmittance T(r, mu) to the top of the atmosphere;
//   2. direct irradiance on the ground, delta_E(r, mu_s) (kept out of the final table);
//   3. single scattering delta_R, delta_M (Rayleigh, Mie), without phase functions;
//   4. for n = 2..orders: scattering density J_n from order n-1 (and ground light from the
//      irradiance of order n-2), indirect irradiance of order n-1, scattering of order n by
//      integrating J_n along the view rays; accumulated into the final tables.
// The spectral tables are converted to linear Rec.709 as they are accumulated (spectrum.h).
#include <sunshift/atmosphere/luts.h>

#include <algorithm>
#include <array>
#include <cmath>

#include <sunshift/core/parallel.h>

#include "lut_coords.h"

namespace sunshift::atmosphere {
namespace {

using detail::Geometry;
using detail::ScatteringSize;
constexpr int N = kBands;

// Integration steps (Bruneton uses 500 for transmittance and 50 for single scattering).
constexpr int kTransmittanceSteps = 500;
constexpr int kSingleScatteringSteps = 50;
constexpr int kMultipleScatteringSteps = 50;
static_assert(kSingleScatteringSteps < 64 && kMultipleScatteringSteps < 64, "RaySamples holds 64");
// Incident directions of the scattering density: kThetaSteps x 2 kThetaSteps (as Bruneton).
constexpr int kThetaSteps = 16;
// Indirect irradiance: kIrrThetaSteps/2 x 2 kIrrThetaSteps over the upper hemisphere.
constexpr int kIrrThetaSteps = 32;

struct Context {
    const AtmosphereModel& m;
    Geometry g;
    int tw, th;
    const float* T;  // transmittance [th][tw][N]
    ScatteringSize sn;
    int iw, ih;
};

using Spec = std::array<float, N>;

[[gnu::always_inline]] inline void transmittance_top(const Context& c, double r, double mu, float* out) {
    double fx, fy;
    detail::transmittance_index(c.g, r, mu, c.tw, c.th, fx, fy);
    detail::sample2<N>(c.T, c.tw, c.th, fx, fy, out);
}

// Transmittance between (r, mu) and the point at distance d along the ray: the ratio of the
// transmittances of the two points to the top of the atmosphere (for rays that hit the ground,
// of the reversed rays, which do not), clamped to 1.
void transmittance_segment(const Context& c, double r, double mu, double d, bool ground, float* out) {
    const double r_d = clamp_radius(c.m, std::sqrt(d * d + 2.0 * r * mu * d + r * r));
    const double mu_d = clamp_cosine((r * mu + d) / r_d);
    float a[N], b[N];
    if (ground) {
        transmittance_top(c, r_d, -mu_d, a);
        transmittance_top(c, r, -mu, b);
    } else {
        transmittance_top(c, r, mu, a);
        transmittance_top(c, r_d, mu_d, b);
    }
    for (int k = 0; k < N; ++k) out[k] = b[k] > 0.0f ? std::min(1.0f, a[k] / b[k]) : 0.0f;
}

// Transmittance to the sun times the visible fraction of its disc above the horizon
// (a smoothstep over mu_s - cos(theta_h) = +-sin(theta_h) alpha_s, Bruneton's approximation).
void transmittance_to_sun(const Context& c, double r, double mu_s, float* out) {
    const double sin_h = c.m.bottom_radius / r;
    const double cos_h = -std::sqrt(std::fmax(0.0, 1.0 - sin_h * sin_h));
    const double e = sin_h * c.m.sun_angular_radius;
    double t = std::clamp((mu_s - cos_h + e) / (2.0 * e), 0.0, 1.0);
    t = t * t * (3.0 - 2.0 * t);
    transmittance_top(c, r, mu_s, out);
    for (int k = 0; k < N; ++k) out[k] *= float(t);
}

// Optical lengths (integral of density ds) of the three species from (r, mu) to the top.
std::array<double, 3> optical_lengths_to_top(const AtmosphereModel& m, double r, double mu) {
    const double d = distance_to_top(m, r, mu);
    const double dx = d / kTransmittanceSteps;
    std::array<double, 3> sum{};
    for (int i = 0; i <= kTransmittanceSteps; ++i) {
        const double d_i = i * dx;
        const double alt = std::sqrt(d_i * d_i + 2.0 * r * mu * d_i + r * r) - m.bottom_radius;
        const double w = (i == 0 || i == kTransmittanceSteps) ? 0.5 : 1.0;
        sum[0] += w * rayleigh_density(m, alt);
        sum[1] += w * mie_density(m, alt);
        sum[2] += w * ozone_density(alt);
    }
    for (double& s : sum) s *= dx;
    return sum;
}

struct SpectralTables {
    LargeFloatVector delta_irradiance;  // [ih][iw][N]
    LargeFloatVector delta_rayleigh;    // [tex][N]
    LargeFloatVector delta_mie;
    LargeFloatVector delta_multiple;
    LargeFloatVector density;
};

// Radiance arriving at (r, mu) after `order` bounces in the atmosphere (no ground bounce
// last), from the delta tables: order 1 applies the phase functions to delta_R, delta_M.
void scattering_of_order(const Context& c, const SpectralTables& t, double r, double mu,
                         double mu_s, double nu, bool ground, int order, float* out) {
    const auto idx = detail::scattering_index(c.g, c.m, c.sn, r, mu, mu_s, nu, ground);
    if (order == 1) {
        float ray[N], mie[N];
        detail::sample4<N>(t.delta_rayleigh.data(), c.sn, idx, ray);
        detail::sample4<N>(t.delta_mie.data(), c.sn, idx, mie);
        const float pr = float(rayleigh_phase(nu)), pm = float(mie_phase(c.m.mie_g, nu));
        for (int k = 0; k < N; ++k) out[k] = ray[k] * pr + mie[k] * pm;
    } else {
        detail::sample4<N>(t.delta_multiple.data(), c.sn, idx, out);
    }
}

// Iterate over every scattering texel as (ir, imu) rows x (imu_s, inu) columns.
template <class Fn>
void for_each_scattering_texel(const ScatteringSize& n, const ExecContext& ctx, Fn&& fn) {
    const TileGrid grid(Roi{0, 0, n.mu_s * n.nu, n.r * n.mu}, 32);
    parallel_tiles(grid, ctx, [&](const Tile& tile) {
        for (int y = tile.roi.y0; y < tile.roi.y1; ++y)
            for (int x = tile.roi.x0; x < tile.roi.x1; ++x)
                fn(y / n.mu, y % n.mu, x / n.nu, x % n.nu);
    });
}

struct TexelParams {
    double r, mu, mu_s, nu;
    bool ground;
};

TexelParams texel_params(const Context& c, int ir, int imu, int imus, int inu) {
    TexelParams p;
    p.r = c.g.r_from_rho(c.g.H * double(ir) / (c.sn.r - 1));
    detail::index_to_mu(c.g, p.r, imu, c.sn.mu, p.mu, p.ground);
    p.mu_s = detail::x_to_mu_s(c.g, c.m, double(imus) / (c.sn.mu_s - 1));
    p.nu = detail::clamp_nu(2.0 * inu / (c.sn.nu - 1) - 1.0, p.mu, p.mu_s);
    return p;
}

// Iterate over the scattering table by rows (ir, imu): a view ray's sample points, and so
// its transmittance and densities, are shared by every (mu_s, nu) column of the row.
template <class Fn>
void for_each_scattering_row(const ScatteringSize& n, const ExecContext& ctx, Fn&& fn) {
    const TileGrid grid(Roi{0, 0, 1, n.r * n.mu}, 4);
    parallel_tiles(grid, ctx, [&](const Tile& tile) {
        for (int y = tile.roi.y0; y < tile.roi.y1; ++y) fn(y / n.mu, y % n.mu);
    });
}

// The sample points of one view ray (r, mu), with the transmittance from the ray's origin.
struct RaySamples {
    double r = 0.0, mu = 0.0, dx = 0.0;
    bool ground = false;
    int count = 0;
    std::array<double, 64> d{}, r_d{}, mu_d{};
    std::array<Spec, 64> t_view{};
};

void ray_samples(const Context& c, int ir, int imu, int steps, RaySamples& rs) {
    rs.r = c.g.r_from_rho(c.g.H * double(ir) / (c.sn.r - 1));
    detail::index_to_mu(c.g, rs.r, imu, c.sn.mu, rs.mu, rs.ground);
    rs.dx = distance_to_boundary(c.m, rs.r, rs.mu, rs.ground) / steps;
    rs.count = steps + 1;
    // T(x, x_d) = T_top(x) / T_top(x_d) (the reversed rays for rays that hit the ground).
    float t0[N];
    transmittance_top(c, rs.r, rs.ground ? -rs.mu : rs.mu, t0);
    for (int i = 0; i < rs.count; ++i) {
        const double d = i * rs.dx;
        const double r_d = clamp_radius(c.m, std::sqrt(d * d + 2.0 * rs.r * rs.mu * d + rs.r * rs.r));
        const double mu_d = clamp_cosine((rs.r * rs.mu + d) / r_d);
        rs.d[std::size_t(i)] = d;
        rs.r_d[std::size_t(i)] = r_d;
        rs.mu_d[std::size_t(i)] = mu_d;
        float td[N];
        transmittance_top(c, r_d, rs.ground ? -mu_d : mu_d, td);
        Spec& tv = rs.t_view[std::size_t(i)];
        for (int k = 0; k < N; ++k) {
            const float num = rs.ground ? td[k] : t0[k], den = rs.ground ? t0[k] : td[k];
            tv[std::size_t(k)] = den > 0.0f ? std::min(1.0f, num / den) : 0.0f;
        }
    }
}

// mu_s and nu of column (imus, inu) for a ray of cosine mu (nu clamped to its valid range).
void column_params(const Context& c, double mu, int imus, int inu, double& mu_s, double& nu) {
    mu_s = detail::x_to_mu_s(c.g, c.m, double(imus) / (c.sn.mu_s - 1));
    nu = detail::clamp_nu(2.0 * inu / (c.sn.nu - 1) - 1.0, mu, mu_s);
}

// Single scattering (Bruneton's ComputeSingleScattering): the trapezoidal integral along the
// view ray of T(x, x_d) T_sun(x_d) rho(x_d), times E_sun beta at sea level.
void compute_single_scattering(const Context& c, SpectralTables& t, const ExecContext& ctx) {
    const std::size_t texels = std::size_t(c.sn.r) * c.sn.mu * c.sn.mu_s * c.sn.nu;
    t.delta_rayleigh.assign(texels * N, 0.0f);
    t.delta_mie.assign(texels * N, 0.0f);
    for_each_scattering_row(c.sn, ctx, [&](int ir, int imu) {
        RaySamples rs;
        ray_samples(c, ir, imu, kSingleScatteringSteps, rs);
        std::array<float, 64> wr{}, wm{};
        for (int i = 0; i < rs.count; ++i) {
            const double w = (i == 0 || i == rs.count - 1) ? 0.5 : 1.0;
            const double alt = rs.r_d[std::size_t(i)] - c.m.bottom_radius;
            wr[std::size_t(i)] = float(w * rayleigh_density(c.m, alt));
            wm[std::size_t(i)] = float(w * mie_density(c.m, alt));
        }
        for (int imus = 0; imus < c.sn.mu_s; ++imus)
            for (int inu = 0; inu < c.sn.nu; ++inu) {
                double mu_s, nu;
                column_params(c, rs.mu, imus, inu, mu_s, nu);
                float ray[N] = {}, mie[N] = {};
                for (int i = 0; i < rs.count; ++i) {
                    const std::size_t ii = std::size_t(i);
                    const double mu_s_d = clamp_cosine((rs.r * mu_s + rs.d[ii] * nu) / rs.r_d[ii]);
                    float ts[N];
                    transmittance_to_sun(c, rs.r_d[ii], mu_s_d, ts);
                    const Spec& tv = rs.t_view[ii];
                    for (int k = 0; k < N; ++k) {
                        const float tt = tv[std::size_t(k)] * ts[k];
                        ray[k] += tt * wr[ii];
                        mie[k] += tt * wm[ii];
                    }
                }
                const std::size_t o = detail::scattering_offset(c.sn, ir, imu, imus, inu) * N;
                for (int k = 0; k < N; ++k) {
                    const std::size_t kk = std::size_t(k);
                    t.delta_rayleigh[o + kk] = float(double(ray[k]) * rs.dx * c.m.solar_irradiance[kk] * c.m.rayleigh_scattering[kk]);
                    t.delta_mie[o + kk] = float(double(mie[k]) * rs.dx * c.m.solar_irradiance[kk] * c.m.mie_scattering[kk]);
                }
            }
    });
}

// Scattering density J_n(r, mu, mu_s, nu) = sum over species of beta_s(r) times the
// integral over incident directions w_i of L_{n-1}(w_i) P_s(w . w_i) dw_i, where L_{n-1} is
// the radiance after n-1 bounces, including light whose last bounce is on the ground.
//
// L_{n-1} depends on (r, mu_s) and the incident direction only, so it is gathered once per
// (r, mu_s) on a fixed grid of 16 x 32 directions (the sun at azimuth 0) and then integrated
// against every view direction of the group. The Rayleigh part uses that P_R is quadratic in
// w . w_i: sum_i L_i dw_i (1 + (w . w_i)^2) = M0 + w^T M2 w with the moments M0 = sum L_i dw_i
// and M2 = sum L_i dw_i w_i w_i^T, which is exact for the same quadrature. The Mie part is a
// direct sum, using the mirror symmetry of L about the sun's vertical plane to halve it.
void compute_scattering_density(const Context& c, SpectralTables& t, int order,
                                const ExecContext& ctx) {
    const std::size_t texels = std::size_t(c.sn.r) * c.sn.mu * c.sn.mu_s * c.sn.nu;
    t.density.assign(texels * N, 0.0f);
    constexpr int kPhi = kThetaSteps;  // phi in [0, pi], mirrored to [pi, 2 pi]
    constexpr int kDirs = kThetaSteps * kPhi;
    const double dtheta = kPi / kThetaSteps, dphi = kPi / kThetaSteps;
    const TileGrid grid(Roi{0, 0, c.sn.mu_s, c.sn.r}, 1);
    parallel_tiles(grid, ctx, [&](const Tile& tile) {
        const int imus = tile.roi.x0, ir = tile.roi.y0;
        const double r = c.g.r_from_rho(c.g.H * double(ir) / (c.sn.r - 1));
        const double mu_s = detail::x_to_mu_s(c.g, c.m, double(imus) / (c.sn.mu_s - 1));
        const double sin_s = std::sqrt(std::fmax(0.0, 1.0 - mu_s * mu_s));
        // Incident radiance on the half grid (phi in [0, pi]) with its solid angle.
        std::vector<std::array<double, 3>> dir(kDirs);
        std::vector<Spec> L(kDirs);
        double m0[N] = {}, m2[6][N] = {};
        for (int l = 0; l < kThetaSteps; ++l) {
            const double theta = (l + 0.5) * dtheta;
            const double ct = std::cos(theta), st = std::sin(theta);
            const bool ground = ray_hits_ground(c.m, r, ct);
            float t_ground[N] = {};
            double d_ground = 0.0;
            if (ground) {
                d_ground = distance_to_bottom(c.m, r, ct);
                transmittance_segment(c, r, ct, d_ground, true, t_ground);
            }
            for (int mphi = 0; mphi < kPhi; ++mphi) {
                const double phi = (mphi + 0.5) * dphi;
                const int i = l * kPhi + mphi;
                dir[std::size_t(i)] = {std::cos(phi) * st, std::sin(phi) * st, ct};
                const double domega = dtheta * dphi * st;
                const double nu1 = sin_s * dir[std::size_t(i)][0] + mu_s * ct;
                float li[N];
                scattering_of_order(c, t, r, ct, mu_s, nu1, ground, order - 1, li);
                if (ground) {
                    // Light reflected by the ground after n-2 bounces: T * albedo / pi * E.
                    const double nx = d_ground * dir[std::size_t(i)][0];
                    const double ny = d_ground * dir[std::size_t(i)][1];
                    const double nz = r + d_ground * ct;
                    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
                    const double mu_g = (sin_s * nx + mu_s * nz) / len;
                    double fx, fy;
                    detail::irradiance_index(c.g, c.m.bottom_radius, mu_g, c.iw, c.ih, fx, fy);
                    float e[N];
                    detail::sample2<N>(t.delta_irradiance.data(), c.iw, c.ih, fx, fy, e);
                    for (int k = 0; k < N; ++k)
                        li[k] += float(t_ground[k] * c.m.ground_albedo / kPi * e[k]);
                }
                // Mirror pair: both halves carry the same radiance.
                const auto& w = dir[std::size_t(i)];
                for (int k = 0; k < N; ++k) {
                    L[std::size_t(i)][std::size_t(k)] = float(li[k] * domega);
                    const double v = 2.0 * li[k] * domega;  // the pair (phi, -phi)
                    m0[k] += v;
                    m2[0][k] += v * w[0] * w[0];
                    m2[1][k] += v * w[1] * w[1];  // y^2 is the same for the mirror
                    m2[2][k] += v * w[2] * w[2];
                    m2[4][k] += v * w[0] * w[2];  // xz likewise; xy and yz cancel
                }
            }
        }
        const double alt = r - c.m.bottom_radius;
        const double rho_r = rayleigh_density(c.m, alt), rho_m = mie_density(c.m, alt);
        for (int imu = 0; imu < c.sn.mu; ++imu) {
            double mu;
            bool ground_unused;
            detail::index_to_mu(c.g, r, imu, c.sn.mu, mu, ground_unused);
            const double sin_v = std::sqrt(std::fmax(0.0, 1.0 - mu * mu));
            for (int inu = 0; inu < c.sn.nu; ++inu) {
                const double nu = detail::clamp_nu(2.0 * inu / (c.sn.nu - 1) - 1.0, mu, mu_s);
                double cphi = 1.0;
                if (sin_v > 1e-9 && sin_s > 1e-9) cphi = std::clamp((nu - mu * mu_s) / (sin_v * sin_s), -1.0, 1.0);
                const double sphi = std::sqrt(std::fmax(0.0, 1.0 - cphi * cphi));
                const double wx = cphi * sin_v, wy = sphi * sin_v, wz = mu;
                float mie[N] = {};
                for (int i = 0; i < kDirs; ++i) {
                    const auto& d = dir[std::size_t(i)];
                    const double base = wx * d[0] + wz * d[2];
                    const float pm = float(mie_phase(c.m.mie_g, clamp_cosine(base + wy * d[1])) +
                                           mie_phase(c.m.mie_g, clamp_cosine(base - wy * d[1])));
                    const float* li = L[std::size_t(i)].data();
                    for (int k = 0; k < N; ++k) mie[k] += pm * li[k];
                }
                const std::size_t o = detail::scattering_offset(c.sn, ir, imu, imus, inu) * N;
                for (int k = 0; k < N; ++k) {
                    const std::size_t kk = std::size_t(k);
                    const double quad = m0[k] + wx * wx * m2[0][k] + wy * wy * m2[1][k] +
                                        wz * wz * m2[2][k] + 2.0 * wx * wz * m2[4][k];
                    const double jr = c.m.rayleigh_scattering[kk] * rho_r * 3.0 / (16.0 * kPi) * quad;
                    const double jm = c.m.mie_scattering[kk] * rho_m * double(mie[k]);
                    t.density[o + kk] = float(jr + jm);
                }
            }
        }
    });
}

// Scattering of order n: the integral along the view ray of T(x, x_t) J_n(x_t) dt.
//
// Every texel of a row (ir, imu) integrates along the same ray, so for each sample point the
// density table is first interpolated in r and mu into a (mu_s, nu) slice; each column then
// needs only a bilinear lookup in that slice. Samples are the outer loop so that the slice
// and the 256 column sums stay in cache. The weights are those of the 4D interpolation, so
// the result equals sampling the 4D table directly.
void compute_multiple_scattering(const Context& c, SpectralTables& t, const ExecContext& ctx) {
    const std::size_t texels = std::size_t(c.sn.r) * c.sn.mu * c.sn.mu_s * c.sn.nu;
    t.delta_multiple.assign(texels * N, 0.0f);
    const int cols = c.sn.mu_s * c.sn.nu;
    for_each_scattering_row(c.sn, ctx, [&](int ir, int imu) {
        RaySamples rs;
        ray_samples(c, ir, imu, kMultipleScatteringSteps, rs);
        const std::size_t ncols = std::size_t(cols);
        std::vector<double> col_mu_s(ncols), col_nu(ncols), col_fnu(ncols);
        for (int imus = 0; imus < c.sn.mu_s; ++imus)
            for (int inu = 0; inu < c.sn.nu; ++inu) {
                const std::size_t k = std::size_t(imus * c.sn.nu + inu);
                column_params(c, rs.mu, imus, inu, col_mu_s[k], col_nu[k]);
                col_fnu[k] = std::clamp((col_nu[k] + 1.0) * 0.5, 0.0, 1.0) * (c.sn.nu - 1);
            }
        std::vector<float> sums(ncols * N, 0.0f);
        std::vector<float> slice(ncols * N);
        for (int i = 0; i < rs.count; ++i) {
            const std::size_t ii = std::size_t(i);
            // Interpolate the density in (r, mu) at this sample: a (mu_s, nu) slice.
            const auto base = detail::scattering_index(c.g, c.m, c.sn, rs.r_d[ii], rs.mu_d[ii], 1.0, 0.0, rs.ground);
            const auto split = [](double f, int lo, int hi, int& i0, int& i1, float& w) {
                detail::split_index(f, lo, hi, i0, i1, w);
            };
            int r0, r1, m0, m1;
            float tr, tm;
            split(base.fr, 0, c.sn.r - 1, r0, r1, tr);
            split(base.fmu, base.mu_lo, base.mu_hi, m0, m1, tm);
            const float w00 = (1 - tr) * (1 - tm), w01 = (1 - tr) * tm, w10 = tr * (1 - tm), w11 = tr * tm;
            const float* p00 = t.density.data() + detail::scattering_offset(c.sn, r0, m0, 0, 0) * N;
            const float* p01 = t.density.data() + detail::scattering_offset(c.sn, r0, m1, 0, 0) * N;
            const float* p10 = t.density.data() + detail::scattering_offset(c.sn, r1, m0, 0, 0) * N;
            const float* p11 = t.density.data() + detail::scattering_offset(c.sn, r1, m1, 0, 0) * N;
            for (std::size_t k = 0; k < slice.size(); ++k)
                slice[k] = w00 * p00[k] + w01 * p01[k] + w10 * p10[k] + w11 * p11[k];
            const float w = (i == 0 || i == rs.count - 1) ? 0.5f : 1.0f;
            const Spec& tv = rs.t_view[ii];
            for (int col = 0; col < cols; ++col) {
                const std::size_t cc = std::size_t(col);
                const double mu_s_d = clamp_cosine((rs.r * col_mu_s[cc] + rs.d[ii] * col_nu[cc]) / rs.r_d[ii]);
                int s0, s1, u0, u1;
                float ts, tu;
                split(detail::mu_s_to_x(c.g, c.m, mu_s_d) * (c.sn.mu_s - 1), 0, c.sn.mu_s - 1, s0, s1, ts);
                split(col_fnu[cc], 0, c.sn.nu - 1, u0, u1, tu);
                const float* q00 = slice.data() + std::size_t(s0 * c.sn.nu + u0) * N;
                const float* q01 = slice.data() + std::size_t(s0 * c.sn.nu + u1) * N;
                const float* q10 = slice.data() + std::size_t(s1 * c.sn.nu + u0) * N;
                const float* q11 = slice.data() + std::size_t(s1 * c.sn.nu + u1) * N;
                const float a00 = (1 - ts) * (1 - tu), a01 = (1 - ts) * tu, a10 = ts * (1 - tu), a11 = ts * tu;
                float* out = sums.data() + cc * N;
                for (int k = 0; k < N; ++k) {
                    const float j = a00 * q00[k] + a01 * q01[k] + a10 * q10[k] + a11 * q11[k];
                    out[k] += w * j * tv[std::size_t(k)];
                }
            }
        }
        for (int col = 0; col < cols; ++col) {
            const std::size_t o = detail::scattering_offset(c.sn, ir, imu, col / c.sn.nu, col % c.sn.nu) * N;
            for (int k = 0; k < N; ++k)
                t.delta_multiple[o + std::size_t(k)] = float(double(sums[std::size_t(col) * N + std::size_t(k)]) * rs.dx);
        }
    });
}

// Indirect irradiance of order n on a horizontal surface: the integral over the upper
// hemisphere of L_n(w) cos(theta) dw.
void compute_indirect_irradiance(const Context& c, SpectralTables& t, int order,
                                 LargeFloatVector& out, const ExecContext& ctx) {
    out.assign(std::size_t(c.iw) * c.ih * N, 0.0f);
    const double dtheta = kPi / kIrrThetaSteps, dphi = kPi / kIrrThetaSteps;
    const TileGrid grid(Roi{0, 0, c.iw, c.ih}, 8);
    parallel_tiles(grid, ctx, [&](const Tile& tile) {
        for (int j = tile.roi.y0; j < tile.roi.y1; ++j)
            for (int i = tile.roi.x0; i < tile.roi.x1; ++i) {
                double r, mu_s;
                detail::irradiance_params(c.g, i, j, c.iw, c.ih, r, mu_s);
                const double sin_s = std::sqrt(std::fmax(0.0, 1.0 - mu_s * mu_s));
                double sum[N] = {};
                for (int a = 0; a < kIrrThetaSteps / 2; ++a) {
                    const double theta = (a + 0.5) * dtheta;
                    const double ct = std::cos(theta), st = std::sin(theta);
                    for (int b = 0; b < 2 * kIrrThetaSteps; ++b) {
                        const double phi = (b + 0.5) * dphi;
                        const double nu = sin_s * std::cos(phi) * st + mu_s * ct;
                        float l[N];
                        scattering_of_order(c, t, r, ct, mu_s, nu, false, order, l);
                        const double w = ct * dtheta * dphi * st;
                        for (int k = 0; k < N; ++k) sum[k] += w * l[k];
                    }
                }
                float* o = out.data() + (std::size_t(j) * c.iw + i) * N;
                for (int k = 0; k < N; ++k) o[k] = float(sum[k]);
            }
    });
}

// Accumulate a spectral scattering table into an RGB one, optionally divided by the Rayleigh
// phase function at each texel's nu (the convention of the final scattering table).
void accumulate_rgb(const Context& c, const LargeFloatVector& spectral, bool divide_by_rayleigh,
                    LargeFloatVector& rgb, const ExecContext& ctx) {
    const auto& w = spectrum_to_rgb_weights();
    for_each_scattering_texel(c.sn, ctx, [&](int ir, int imu, int imus, int inu) {
        const std::size_t o = detail::scattering_offset(c.sn, ir, imu, imus, inu);
        double scale = 1.0;
        if (divide_by_rayleigh) scale = 1.0 / rayleigh_phase(texel_params(c, ir, imu, imus, inu).nu);
        for (int ch = 0; ch < 3; ++ch) {
            double v = 0.0;
            for (int k = 0; k < N; ++k) v += w[std::size_t(ch)][std::size_t(k)] * spectral[o * N + std::size_t(k)];
            rgb[o * 3 + std::size_t(ch)] += float(v * scale);
        }
    });
}

}  // namespace

Status build_luts(AtmosphereLuts& out, const AtmosphereSettings& settings, const ExecContext& ctx,
                  const ProgressFn& progress) {
    SUNSHIFT_RETURN_IF_ERROR(validate(settings));
    auto report = [&](double f, const char* step) {
        if (progress) progress(f, step);
    };
    AtmosphereLuts luts;
    luts.settings = settings;
    luts.model = make_model(settings);
    const AtmosphereModel& m = luts.model;
    const int tw = settings.transmittance_width, th = settings.transmittance_height;
    const int iw = settings.irradiance_width, ih = settings.irradiance_height;
    const ScatteringSize sn{settings.scattering_r, settings.scattering_mu, settings.scattering_mu_s,
                            settings.scattering_nu};
    const Geometry g(m);

    // 1. Transmittance.
    report(0.0, "transmittance");
    luts.transmittance.assign(std::size_t(tw) * th * N, 0.0f);
    parallel_tiles(TileGrid(Roi{0, 0, tw, th}, 16), ctx, [&](const Tile& tile) {
        for (int j = tile.roi.y0; j < tile.roi.y1; ++j)
            for (int i = tile.roi.x0; i < tile.roi.x1; ++i) {
                double r, mu;
                detail::transmittance_params(g, i, j, tw, th, r, mu);
                const auto len = optical_lengths_to_top(m, r, mu);
                float* o = luts.transmittance.data() + (std::size_t(j) * tw + i) * N;
                for (int k = 0; k < N; ++k) {
                    const std::size_t kk = std::size_t(k);
                    o[k] = float(std::exp(-(m.rayleigh_scattering[kk] * len[0] +
                                            m.mie_extinction[kk] * len[1] +
                                            m.absorption_extinction[kk] * len[2])));
                }
            }
    });
    const Context c{m, g, tw, th, luts.transmittance.data(), sn, iw, ih};

    // 2. Direct irradiance: solar irradiance x transmittance x the average cosine over the
    // visible part of the sun disc (Bruneton's approximation near the horizon).
    SpectralTables t;
    t.delta_irradiance.assign(std::size_t(iw) * ih * N, 0.0f);
    for (int j = 0; j < ih; ++j)
        for (int i = 0; i < iw; ++i) {
            double r, mu_s;
            detail::irradiance_params(g, i, j, iw, ih, r, mu_s);
            const double a = m.sun_angular_radius;
            const double cosine = mu_s < -a ? 0.0 : (mu_s > a ? mu_s : (mu_s + a) * (mu_s + a) / (4.0 * a));
            float tr[N];
            transmittance_top(c, r, mu_s, tr);
            float* o = t.delta_irradiance.data() + (std::size_t(j) * iw + i) * N;
            for (int k = 0; k < N; ++k) o[k] = float(m.solar_irradiance[std::size_t(k)] * tr[k] * cosine);
        }

    // 3. Single scattering.
    report(0.05, "single scattering");
    compute_single_scattering(c, t, ctx);
    const std::size_t texels = luts.scattering_texels();
    luts.scattering.assign(texels * 3, 0.0f);
    luts.single_mie.assign(texels * 3, 0.0f);
    accumulate_rgb(c, t.delta_rayleigh, false, luts.scattering, ctx);
    accumulate_rgb(c, t.delta_mie, false, luts.single_mie, ctx);

    // 4. Multiple scattering orders.
    LargeFloatVector irradiance_spectral(std::size_t(iw) * ih * N, 0.0f);
    const int orders = settings.scattering_orders;
    for (int order = 2; order <= orders; ++order) {
        const double f0 = 0.15 + 0.85 * double(order - 2) / std::max(1, orders - 1);
        report(f0, "scattering density");
        compute_scattering_density(c, t, order, ctx);
        report(f0 + 0.2 / std::max(1, orders - 1), "indirect irradiance");
        LargeFloatVector indirect;
        compute_indirect_irradiance(c, t, order - 1, indirect, ctx);
        for (std::size_t i = 0; i < indirect.size(); ++i) irradiance_spectral[i] += indirect[i];
        t.delta_irradiance = std::move(indirect);
        report(f0 + 0.3 / std::max(1, orders - 1), "multiple scattering");
        compute_multiple_scattering(c, t, ctx);
        accumulate_rgb(c, t.delta_multiple, true, luts.scattering, ctx);
    }
    // As in Bruneton 2017, the sky irradiance holds orders 1..orders-1 of scattered light
    // (with one order only, the single-scattering irradiance).
    if (orders == 1) {
        LargeFloatVector indirect;
        compute_indirect_irradiance(c, t, 1, indirect, ctx);
        irradiance_spectral = std::move(indirect);
    }
    luts.irradiance.assign(std::size_t(iw) * ih * 3, 0.0f);
    const auto& w = spectrum_to_rgb_weights();
    for (std::size_t i = 0; i < std::size_t(iw) * ih; ++i)
        for (int ch = 0; ch < 3; ++ch) {
            double v = 0.0;
            for (int k = 0; k < N; ++k) v += w[std::size_t(ch)][std::size_t(k)] * irradiance_spectral[i * N + std::size_t(k)];
            luts.irradiance[i * 3 + std::size_t(ch)] = float(v);
        }
    report(1.0, "done");
    out = std::move(luts);
    return Status::ok();
}

}  // namespace sunshift::atmosphere
