// Rendering from the atmosphere LUTs (Bruneton 2017, "rendering"): sky radiance along a view
// ray, aerial perspective between the camera and a point, sun and sky irradiance, and the
// sun disc. All results are linear Rec.709 in absolute units: radiance scaled so that
// 0.2126 R + 0.7152 G + 0.0722 B is luminance in cd/m^2, irradiance so that it is
// illuminance in lux.
//
// Positions are in metres relative to the planet centre; directions are unit vectors.
#pragma once

#include <glm/vec3.hpp>

#include <sunshift/atmosphere/luts.h>

namespace sunshift::atmosphere {

using Rgb = glm::dvec3;

class Sky {
public:
    /// Keeps a reference: `luts` must outlive the Sky.
    explicit Sky(const AtmosphereLuts& luts);

    const AtmosphereLuts& luts() const { return m_luts; }

    /// Radiance of the sky (in-scattered light) seen from `camera` along `view` with the sun
    /// towards `sun`, without the sun disc; `transmittance` (if not null) receives the
    /// transmittance of the ray to the top of the atmosphere (0 if it hits the ground).
    Rgb sky_radiance(const glm::dvec3& camera, const glm::dvec3& view, const glm::dvec3& sun,
                     Rgb* transmittance = nullptr) const;

    /// In-scattered radiance between `camera` and `point`, and the transmittance between them
    /// (aerial perspective: seen radiance = T * L_point + in-scatter).
    Rgb sky_radiance_to_point(const glm::dvec3& camera, const glm::dvec3& point,
                              const glm::dvec3& sun, Rgb* transmittance) const;

    /// Direct sun irradiance and sky irradiance on a surface at `point` with `normal`.
    /// Sky irradiance uses the horizontal-surface table with the (1 + n.up) / 2 factor.
    void sun_and_sky_irradiance(const glm::dvec3& point, const glm::dvec3& normal,
                                const glm::dvec3& sun, Rgb& sun_irradiance,
                                Rgb& sky_irradiance) const;

    /// Radiance of the sun disc seen from `camera` along `view`, or 0 outside the disc.
    /// `size_scale` enlarges the disc keeping its irradiance (so a bigger sun is dimmer per
    /// pixel); limb darkening follows I(mu) / I(1) = 1 - 0.6 (1 - mu).
    Rgb sun_radiance(const glm::dvec3& camera, const glm::dvec3& view, const glm::dvec3& sun,
                     double size_scale = 1.0) const;

    /// Spectral transmittance to the top of the atmosphere from radius r along mu.
    Spectrum transmittance_spectrum(double r, double mu) const;

private:
    Rgb scattering_rgb(double r, double mu, double mu_s, double nu, bool ground,
                       Rgb* single_mie) const;
    Rgb transmittance_rgb(double r, double mu) const;

    const AtmosphereLuts& m_luts;
    // Derived geometry (planet radii, H, the mu_s map constant), computed once.
    double m_rb, m_rt, m_H, m_A;
};

}  // namespace sunshift::atmosphere
