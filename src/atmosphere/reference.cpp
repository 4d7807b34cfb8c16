// Direct double-precision integration of single and double scattering (see reference.h).
#include <sunshift/atmosphere/reference.h>

#include <cmath>

namespace sunshift::atmosphere {
namespace {

using V3 = std::array<double, 3>;
constexpr int N = kBands;

double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const V3& a) { return std::sqrt(dot(a, a)); }
V3 add(const V3& a, const V3& b, double t) { return {a[0] + t * b[0], a[1] + t * b[1], a[2] + t * b[2]}; }

// Densities (Rayleigh, Mie, ozone) at point p.
std::array<double, 3> densities(const AtmosphereModel& m, const V3& p) {
    const double alt = norm(p) - m.bottom_radius;
    return {rayleigh_density(m, alt), mie_density(m, alt), ozone_density(alt)};
}

void transmittance_from_depth(const AtmosphereModel& m, const std::array<double, 3>& tau, SpectrumD& t) {
    for (int k = 0; k < N; ++k) {
        const std::size_t i = std::size_t(k);
        t[i] = std::exp(-(m.rayleigh_scattering[i] * tau[0] + m.mie_extinction[i] * tau[1] +
                          m.absorption_extinction[i] * tau[2]));
    }
}

// Advance a running optical depth by one trapezoid step from density `prev` to `rho`.
void accumulate_depth(std::array<double, 3>& tau, std::array<double, 3>& prev,
                      const std::array<double, 3>& rho, double dx) {
    for (int s = 0; s < 3; ++s) tau[std::size_t(s)] += 0.5 * (prev[std::size_t(s)] + rho[std::size_t(s)]) * dx;
    prev = rho;
}

// Distance from p along unit d to the atmosphere boundary (ground or top), and whether the
// ground was hit.
double boundary(const AtmosphereModel& m, const V3& p, const V3& d, bool& ground) {
    const double r = norm(p), mu = dot(p, d) / r;
    ground = ray_hits_ground(m, r, mu);
    return distance_to_boundary(m, r, mu, ground);
}

// Transmittance from p to the sun (0 if the ground is in the way).
void sun_transmittance(const AtmosphereModel& m, const V3& p, const V3& sun, int steps, SpectrumD& t) {
    bool ground;
    const double d = boundary(m, p, sun, ground);
    if (ground) {
        t.fill(0.0);
        return;
    }
    std::array<double, 3> tau{};
    const double dx = d / steps;
    for (int i = 0; i <= steps; ++i) {
        const auto rho = densities(m, add(p, sun, i * dx));
        const double w = (i == 0 || i == steps) ? 0.5 : 1.0;
        for (int s = 0; s < 3; ++s) tau[std::size_t(s)] += w * rho[std::size_t(s)] * dx;
    }
    transmittance_from_depth(m, tau, t);
}

// Single scattering from p along d; also returns the ground point's contribution G (sunlight
// reflected by the ground at the end of the ray, attenuated back to p) when the ray hits it.
void single(const AtmosphereModel& m, const V3& p, const V3& d, const V3& sun,
            const ReferenceSettings& rs, SpectrumD& l1, SpectrumD& g) {
    l1.fill(0.0);
    g.fill(0.0);
    bool ground;
    const double len = boundary(m, p, d, ground);
    const double dx = len / rs.view_steps;
    const double nu = dot(d, sun);
    const double pr = rayleigh_phase(nu), pm = mie_phase(m.mie_g, nu);
    std::array<double, 3> tau{};
    std::array<double, 3> prev = densities(m, p);
    SpectrumD tv, ts;
    for (int i = 0; i <= rs.view_steps; ++i) {
        const V3 q = add(p, d, i * dx);
        const auto rho = densities(m, q);
        if (i > 0) accumulate_depth(tau, prev, rho, dx);
        transmittance_from_depth(m, tau, tv);
        sun_transmittance(m, q, sun, rs.sun_steps, ts);
        const double w = (i == 0 || i == rs.view_steps) ? 0.5 : 1.0;
        for (int k = 0; k < N; ++k) {
            const std::size_t kk = std::size_t(k);
            l1[kk] += w * dx * tv[kk] * ts[kk] * m.solar_irradiance[kk] *
                      (m.rayleigh_scattering[kk] * rho[0] * pr + m.mie_scattering[kk] * rho[1] * pm);
        }
        if (i == rs.view_steps && ground) {
            const V3 q_end = q;
            const double cosine = std::fmax(0.0, dot(q_end, sun) / norm(q_end));
            for (int k = 0; k < N; ++k) {
                const std::size_t kk = std::size_t(k);
                g[kk] = tv[kk] * m.ground_albedo / kPi * m.solar_irradiance[kk] * ts[kk] * cosine;
            }
        }
    }
}

}  // namespace

void reference_radiance(const AtmosphereModel& m, double r, const V3& view, const V3& sun,
                        const ReferenceSettings& rs, SpectrumD& l1_out, SpectrumD& l2_out) {
    const V3 x{0.0, 0.0, r};
    SpectrumD g;
    single(m, x, view, sun, rs, l1_out, g);
    l2_out.fill(0.0);
    bool ground;
    const double len = boundary(m, x, view, ground);
    const double dx = len / rs.outer_steps;
    const double dtheta = kPi / rs.theta_steps, dphi = kPi / rs.theta_steps;
    std::array<double, 3> tau{};
    std::array<double, 3> prev = densities(m, x);
    SpectrumD tv;
    for (int i = 0; i <= rs.outer_steps; ++i) {
        const V3 y = add(x, view, i * dx);
        const auto rho = densities(m, y);
        if (i > 0) accumulate_depth(tau, prev, rho, dx);
        transmittance_from_depth(m, tau, tv);
        // J2 at y: the sphere of incident directions in a frame whose z axis is y's zenith.
        const V3 up{y[0] / norm(y), y[1] / norm(y), y[2] / norm(y)};
        const V3 e1 = std::abs(up[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
        V3 a{up[1] * e1[2] - up[2] * e1[1], up[2] * e1[0] - up[0] * e1[2], up[0] * e1[1] - up[1] * e1[0]};
        const double an = norm(a);
        a = {a[0] / an, a[1] / an, a[2] / an};
        const V3 b{up[1] * a[2] - up[2] * a[1], up[2] * a[0] - up[0] * a[2], up[0] * a[1] - up[1] * a[0]};
        SpectrumD j{};
        for (int l = 0; l < rs.theta_steps; ++l) {
            const double theta = (l + 0.5) * dtheta;
            for (int mm = 0; mm < 2 * rs.theta_steps; ++mm) {
                const double phi = (mm + 0.5) * dphi;
                const double st = std::sin(theta), ct = std::cos(theta);
                const V3 wi{up[0] * ct + (a[0] * std::cos(phi) + b[0] * std::sin(phi)) * st,
                            up[1] * ct + (a[1] * std::cos(phi) + b[1] * std::sin(phi)) * st,
                            up[2] * ct + (a[2] * std::cos(phi) + b[2] * std::sin(phi)) * st};
                SpectrumD li, gi;
                single(m, y, wi, sun, rs, li, gi);
                const double domega = dtheta * dphi * st;
                const double c = dot(view, wi);
                const double pr = rayleigh_phase(c), pm = mie_phase(m.mie_g, c);
                for (int k = 0; k < N; ++k) {
                    const std::size_t kk = std::size_t(k);
                    j[kk] += (li[kk] + gi[kk]) * domega *
                             (m.rayleigh_scattering[kk] * rho[0] * pr + m.mie_scattering[kk] * rho[1] * pm);
                }
            }
        }
        const double w = (i == 0 || i == rs.outer_steps) ? 0.5 : 1.0;
        for (int k = 0; k < N; ++k) l2_out[std::size_t(k)] += w * dx * tv[std::size_t(k)] * j[std::size_t(k)];
    }
}

}  // namespace sunshift::atmosphere
