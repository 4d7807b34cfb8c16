// Sky, aerial perspective, irradiance and sun-disc rendering from the LUTs.
#include <sunshift/atmosphere/sky.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "lut_coords.h"

namespace sunshift::atmosphere {
namespace {

using detail::Geometry;
constexpr int N = kBands;

// Limb darkening coefficient of the linear law I(mu)/I(1) = 1 - u (1 - mu) (u ~ 0.6 in the
// visible); the disc-averaged intensity is then 1 - u/3.
constexpr double kLimbU = 0.6;

detail::ScatteringSize size_of(const AtmosphereSettings& s) {
    return {s.scattering_r, s.scattering_mu, s.scattering_mu_s, s.scattering_nu};
}

// Move a camera outside the atmosphere to where its view ray enters it; false if it misses.
bool enter_atmosphere(const AtmosphereModel& m, glm::dvec3& camera, const glm::dvec3& view) {
    double r = glm::length(camera);
    if (r <= m.top_radius) return true;
    const double rmu = glm::dot(camera, view);
    const double disc = rmu * rmu - r * r + m.top_radius * m.top_radius;
    const double d = -rmu - safe_sqrt(disc);
    if (disc < 0.0 || d < 0.0) return false;
    camera += view * d;
    return true;
}

}  // namespace

Sky::Sky(const AtmosphereLuts& luts) : m_luts(luts) {
    const Geometry g(luts.model);
    m_rb = g.rb;
    m_rt = g.rt;
    m_H = g.H;
    m_A = g.A;
}

Spectrum Sky::transmittance_spectrum(double r, double mu) const {
    const auto& s = m_luts.settings;
    const Geometry g(m_luts.model, m_rb, m_rt, m_H, m_A);
    double fx, fy;
    detail::transmittance_index(g, r, mu, s.transmittance_width, s.transmittance_height, fx, fy);
    Spectrum out;
    detail::sample2<N>(m_luts.transmittance.data(), s.transmittance_width, s.transmittance_height,
                       fx, fy, out.data());
    return out;
}

Rgb Sky::transmittance_rgb(double r, double mu) const {
    const Spectrum t = transmittance_spectrum(r, mu);
    return {t[kBandR], t[kBandG], t[kBandB]};
}

Rgb Sky::scattering_rgb(double r, double mu, double mu_s, double nu, bool ground,
                        Rgb* single_mie) const {
    const AtmosphereModel& m = m_luts.model;
    Geometry g(m, m_rb, m_rt, m_H, m_A);
    const auto n = size_of(m_luts.settings);
    const auto idx = detail::scattering_index(g, m, n, r, mu, mu_s, nu, ground);
    double s[3], mie[3];
    detail::sample4_pair<3>(m_luts.scattering.data(), m_luts.single_mie.data(), n, idx, s, mie);
    if (single_mie) *single_mie = {mie[0], mie[1], mie[2]};
    return {s[0], s[1], s[2]};
}

Rgb Sky::sky_radiance(const glm::dvec3& camera_in, const glm::dvec3& view, const glm::dvec3& sun,
                      Rgb* transmittance) const {
    const AtmosphereModel& m = m_luts.model;
    glm::dvec3 camera = camera_in;
    if (transmittance) *transmittance = Rgb(1.0);
    if (!enter_atmosphere(m, camera, view)) return Rgb(0.0);
    const double r = clamp_radius(m, glm::length(camera));
    const double mu = clamp_cosine(glm::dot(camera, view) / r);
    const double mu_s = clamp_cosine(glm::dot(camera, sun) / r);
    const double nu = clamp_cosine(glm::dot(view, sun));
    const bool ground = ray_hits_ground(m, r, mu);
    if (transmittance) *transmittance = ground ? Rgb(0.0) : transmittance_rgb(r, mu);
    Rgb mie;
    const Rgb s = scattering_rgb(r, mu, mu_s, nu, ground, &mie);
    return s * rayleigh_phase(nu) + mie * mie_phase(m.mie_g, nu);
}

Rgb Sky::sky_radiance_to_point(const glm::dvec3& camera_in, const glm::dvec3& point,
                               const glm::dvec3& sun, Rgb* transmittance) const {
    const AtmosphereModel& m = m_luts.model;
    glm::dvec3 camera = camera_in;
    const glm::dvec3 view = glm::normalize(point - camera_in);
    if (!enter_atmosphere(m, camera, view)) {
        if (transmittance) *transmittance = Rgb(1.0);
        return Rgb(0.0);
    }
    const double r = clamp_radius(m, glm::length(camera));
    const double mu = clamp_cosine(glm::dot(camera, view) / r);
    const double mu_s = clamp_cosine(glm::dot(camera, sun) / r);
    const double nu = clamp_cosine(glm::dot(view, sun));
    const double d = glm::length(point - camera);
    const bool ground = ray_hits_ground(m, r, mu);
    const RayPoint p = advance(m, r, mu, mu_s, nu, d);

    // T(camera, point) per RGB band, as the ratio of the transmittances to the top.
    Rgb t;
    if (ground)
        t = transmittance_rgb(p.r, -p.mu) / glm::max(transmittance_rgb(r, -mu), Rgb(1e-30));
    else
        t = transmittance_rgb(r, mu) / glm::max(transmittance_rgb(p.r, p.mu), Rgb(1e-30));
    t = glm::min(t, Rgb(1.0));
    if (transmittance) *transmittance = t;

    Rgb mie0, mie1;
    const Rgb s0 = scattering_rgb(r, mu, mu_s, nu, ground, &mie0);
    const Rgb s1 = scattering_rgb(p.r, p.mu, p.mu_s, nu, ground, &mie1);
    const Rgb s = glm::max(s0 - t * s1, Rgb(0.0));
    const Rgb mie = glm::max(mie0 - t * mie1, Rgb(0.0));
    return s * rayleigh_phase(nu) + mie * mie_phase(m.mie_g, nu);
}

void Sky::sun_and_sky_irradiance(const glm::dvec3& point, const glm::dvec3& normal,
                                 const glm::dvec3& sun, Rgb& sun_irradiance,
                                 Rgb& sky_irradiance) const {
    const AtmosphereModel& m = m_luts.model;
    const auto& s = m_luts.settings;
    const double r = clamp_radius(m, glm::length(point));
    const glm::dvec3 up = point / glm::length(point);
    const double mu_s = clamp_cosine(glm::dot(up, sun));
    const Geometry g(m, m_rb, m_rt, m_H, m_A);

    double fx, fy;
    detail::irradiance_index(g, r, mu_s, s.irradiance_width, s.irradiance_height, fx, fy);
    double e[3];
    detail::sample2<3>(m_luts.irradiance.data(), s.irradiance_width, s.irradiance_height, fx, fy, e);
    sky_irradiance = Rgb(e[0], e[1], e[2]) * ((1.0 + glm::dot(normal, up)) * 0.5);

    // Direct sun: E_sun(lambda) T(lambda) times the visible fraction of the disc (smoothstep
    // across the horizon, as in the precompute) and the cosine factor.
    const double sin_h = m.bottom_radius / r;
    const double cos_h = -std::sqrt(std::fmax(0.0, 1.0 - sin_h * sin_h));
    const double eps = sin_h * m.sun_angular_radius;
    double vis = std::clamp((mu_s - cos_h + eps) / (2.0 * eps), 0.0, 1.0);
    vis = vis * vis * (3.0 - 2.0 * vis);
    const Spectrum t = transmittance_spectrum(r, mu_s);
    Spectrum irr;
    for (int k = 0; k < N; ++k) irr[std::size_t(k)] = float(m.solar_irradiance[std::size_t(k)] * t[std::size_t(k)]);
    const auto rgb = spectrum_to_rgb(irr);
    const double cosine = std::fmax(0.0, glm::dot(normal, sun)) * vis;
    sun_irradiance = Rgb(rgb[0], rgb[1], rgb[2]) * cosine;
}

Rgb Sky::sun_radiance(const glm::dvec3& camera_in, const glm::dvec3& view, const glm::dvec3& sun,
                      double size_scale) const {
    const AtmosphereModel& m = m_luts.model;
    const double alpha = m.sun_angular_radius * size_scale;
    const double cos_angle = glm::dot(view, sun);
    if (cos_angle < std::cos(alpha)) return Rgb(0.0);
    glm::dvec3 camera = camera_in;
    if (!enter_atmosphere(m, camera, view)) camera = camera_in;
    const double r = clamp_radius(m, glm::length(camera));
    const double mu = clamp_cosine(glm::dot(camera, view) / r);
    if (glm::length(camera_in) <= m.top_radius && ray_hits_ground(m, r, mu)) return Rgb(0.0);
    const double theta = std::acos(std::fmin(1.0, cos_angle));
    const double x = theta / alpha;
    const double mu_limb = std::sqrt(std::fmax(0.0, 1.0 - x * x));
    // Disc radiance L = E / (pi alpha^2) for a uniform disc; the limb law redistributes it.
    const double limb = (1.0 - kLimbU * (1.0 - mu_limb)) / (1.0 - kLimbU / 3.0);
    const double solid_angle = kPi * alpha * alpha;
    const Spectrum t = transmittance_spectrum(r, mu);
    Spectrum l;
    for (int k = 0; k < N; ++k)
        l[std::size_t(k)] = float(m.solar_irradiance[std::size_t(k)] * t[std::size_t(k)] / solid_angle * limb);
    const auto rgb = spectrum_to_rgb(l);
    return {rgb[0], rgb[1], rgb[2]};
}

}  // namespace sunshift::atmosphere
