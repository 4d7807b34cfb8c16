// Atmosphere LUTs: closed forms, texel <-> parameter round trips, reference integration,
// physical properties of the sky, horizon smoothness and determinism.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/luts.h>
#include <sunshift/atmosphere/render.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/camera.h>

#include "atmosphere/atmosphere_fixture.h"
#include "atmosphere/lut_coords.h"

using namespace sunshift;
using namespace sunshift::atmosphere;

namespace {
double luminance(const Rgb& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }
glm::dvec3 ground_camera(const AtmosphereLuts& l, double altitude = 1.0) {
    return {0.0, 0.0, l.model.bottom_radius + altitude};
}
}  // namespace

TEST_CASE("vertical transmittance of an exponential layer is exp(-beta H (1 - e^(-dh/H)))",
          "[atmosphere][closed-form]") {
    // Rayleigh only: a radial ray from the ground crosses optical depth
    //     tau = beta_R * integral_0^dh exp(-h/H) dh = beta_R H (1 - exp(-dh / H)).
    AtmosphereSettings s = test::small_atmosphere(1);
    s.mie_density_scale = 0.0;
    s.ozone = false;
    AtmosphereLuts l;
    REQUIRE(build_luts(l, s, ExecContext()).is_ok());
    const Sky sky(l);
    const Spectrum t = sky.transmittance_spectrum(l.model.bottom_radius, 1.0);
    const double dh = s.top_radius_m - s.bottom_radius_m, H = s.rayleigh_scale_height_m;
    for (int k = 0; k < kBands; ++k) {
        const double tau = l.model.rayleigh_scattering[std::size_t(k)] * H * (1.0 - std::exp(-dh / H));
        CHECK(t[std::size_t(k)] == Approx(std::exp(-tau)).epsilon(1e-5));
    }
}

TEST_CASE("transmittance between two points is symmetric", "[atmosphere][closed-form]") {
    const auto& l = test::small_luts();
    const Sky sky(l);
    const glm::dvec3 sun = direction_from_az_el(0, 30);
    const glm::dvec3 a = ground_camera(l, 100.0);
    const glm::dvec3 b = a + glm::normalize(glm::dvec3(1.0, 0.0, 0.3)) * 20000.0;
    Rgb tab, tba;
    sky.sky_radiance_to_point(a, b, sun, &tab);
    sky.sky_radiance_to_point(b, a, sun, &tba);
    for (int c = 0; c < 3; ++c) CHECK(tab[c] == Approx(tba[c]).epsilon(0.01));
    CHECK(tab.z < tab.x);  // blue is attenuated more than red
}

TEST_CASE("LUT texel <-> parameter maps round-trip at texel centres", "[atmosphere][luts]") {
    const auto& l = test::small_luts();
    const atmosphere::detail::Geometry g(l.model);
    const auto& s = l.settings;
    for (int j = 0; j < s.transmittance_height; ++j)
        for (int i = 0; i < s.transmittance_width; i += 7) {
            double r, mu, fx, fy;
            atmosphere::detail::transmittance_params(g, i, j, s.transmittance_width, s.transmittance_height, r, mu);
            atmosphere::detail::transmittance_index(g, r, mu, s.transmittance_width, s.transmittance_height, fx, fy);
            REQUIRE(fx == Approx(i).margin(1e-6));
            REQUIRE(fy == Approx(j).margin(1e-6));
        }
    const double r = g.r_from_rho(0.37 * g.H);
    for (int j = 0; j < s.scattering_mu; ++j) {
        double mu;
        bool ground;
        atmosphere::detail::index_to_mu(g, r, j, s.scattering_mu, mu, ground);
        REQUIRE(ground == (j < s.scattering_mu / 2));
        REQUIRE(atmosphere::detail::mu_to_index(g, r, mu, ground, s.scattering_mu) == Approx(j).margin(1e-6));
    }
    for (int i = 0; i < s.scattering_mu_s; ++i) {
        const double x = double(i) / (s.scattering_mu_s - 1);
        REQUIRE(atmosphere::detail::mu_s_to_x(g, l.model, atmosphere::detail::x_to_mu_s(g, l.model, x)) == Approx(x).margin(1e-9));
    }
    // mu_s = 1 maps to the last texel and mu_s_min to the first.
    CHECK(atmosphere::detail::mu_s_to_x(g, l.model, 1.0) == Approx(1.0));
    CHECK(atmosphere::detail::mu_s_to_x(g, l.model, l.model.mu_s_min) == Approx(0.0).margin(1e-9));
}

TEST_CASE("single scattering of a uniform atmosphere matches direct integration in double",
          "[atmosphere][reference]") {
    // Uniform Rayleigh-only atmosphere (scale height 1e9 m): for a ground observer looking
    // at the zenith with the sun at zenith angle theta_s, single scattering is
    //     L = E beta P_R(nu) integral_0^D exp(-beta (t + s(t))) dt,
    // with s(t) the path from height t to the top along the sun. Integrated here with 20000
    // midpoint steps in double; the LUT path (50 trapezoid steps, tables interpolated at the
    // reduced test sizes) must agree within 0.5 % (measured: 0.01 %). The test atmosphere is a tenth as dense as
    // air (vertical optical depth 0.06-0.6), so the interpolation of the tables is tested, not
    // their resolution for an extreme optical depth.
    AtmosphereSettings s = test::small_atmosphere(1);
    s.rayleigh_scale_height_m = 1e9;
    s.rayleigh_k = 1.24062e-7;
    s.mie_density_scale = 0.0;
    s.ozone = false;
    AtmosphereLuts l;
    REQUIRE(build_luts(l, s, ExecContext()).is_ok());
    const Sky sky(l);
    const AtmosphereModel& m = l.model;
    for (double sun_zenith_deg : {0.0, 40.0, 70.0}) {
        INFO("sun zenith " << sun_zenith_deg);
        const double ts = sun_zenith_deg * kPi / 180.0;
        const glm::dvec3 sun(std::sin(ts), 0.0, std::cos(ts));
        const double r0 = m.bottom_radius;
        const double D = m.top_radius - r0;
        Spectrum ref{};
        const int steps = 20000;
        for (int k = 0; k < kBands; ++k) {
            const double beta = m.rayleigh_scattering[std::size_t(k)] * rayleigh_density(m, 0.0);
            double sum = 0.0;
            for (int i = 0; i < steps; ++i) {
                const double t = (i + 0.5) * D / steps;
                const double r = r0 + t;
                const double s_sun = distance_to_top(m, r, std::cos(ts) * 1.0);
                sum += std::exp(-beta * (t + s_sun)) * (D / steps);
            }
            ref[std::size_t(k)] = float(m.solar_irradiance[std::size_t(k)] * beta *
                                        rayleigh_phase(std::cos(ts)) * sum);
        }
        const auto ref_rgb = spectrum_to_rgb(ref);
        const Rgb lut = sky.sky_radiance(glm::dvec3(0, 0, r0), glm::dvec3(0, 0, 1), sun);
        for (int c = 0; c < 3; ++c) CHECK(lut[c] == Approx(ref_rgb[std::size_t(c)]).epsilon(0.005));
    }
}

TEST_CASE("clear-sky energy: zenith luminance and illuminance in the measured range",
          "[atmosphere][physics]") {
    const auto& l = test::small_luts(4);
    const Sky sky(l);
    const glm::dvec3 cam = ground_camera(l);
    const glm::dvec3 sun = direction_from_az_el(0.0, 90.0);
    // Clear-sky zenith luminance with a high sun: a few thousand cd/m^2; direct normal
    // illuminance ~100 klux; diffuse sky illuminance ~5-25 klux.
    const double zenith = luminance(sky.sky_radiance(cam, glm::dvec3(0, 0, 1), sun));
    CHECK(zenith > 1500.0);
    CHECK(zenith < 10000.0);
    Rgb e_sun, e_sky;
    sky.sun_and_sky_irradiance(cam, glm::dvec3(0, 0, 1), sun, e_sun, e_sky);
    CHECK(luminance(e_sun) > 90000.0);
    CHECK(luminance(e_sun) < 135000.0);
    CHECK(luminance(e_sky) > 4000.0);
    CHECK(luminance(e_sky) < 30000.0);
    // The sun disc: about 1.6e9 cd/m^2 at the zenith.
    const double disc = luminance(sky.sun_radiance(cam, sun, sun));
    CHECK(disc > 1.0e9);
    CHECK(disc < 3.0e9);
}

TEST_CASE("a lower sun gives a darker sky and a redder horizon", "[atmosphere][physics]") {
    const auto& l = test::small_luts(4);
    const Sky sky(l);
    const glm::dvec3 cam = ground_camera(l);
    double last_zenith = 1e30, last_ratio = 0.0;
    double zenith_high = 0.0, zenith_low = 0.0;
    for (double el : {60.0, 30.0, 10.0, 3.0}) {
        INFO("sun elevation " << el);
        const glm::dvec3 sun = direction_from_az_el(0.0, el);
        const double z = luminance(sky.sky_radiance(cam, glm::dvec3(0, 0, 1), sun));
        const Rgb h = sky.sky_radiance(cam, direction_from_az_el(0.0, 2.0), sun);
        CHECK(z < last_zenith);
        CHECK(h.x / h.z > last_ratio);
        last_zenith = z;
        last_ratio = h.x / h.z;
        if (el == 60.0) zenith_high = z;
    }
    for (double el : {0.0, -2.0, -4.0, -6.0}) {
        const double z = luminance(sky.sky_radiance(cam, glm::dvec3(0, 0, 1), direction_from_az_el(0.0, el)));
        CHECK(z < last_zenith);
        last_zenith = z;
        zenith_low = z;
    }
    // Civil twilight is orders of magnitude darker than day.
    CHECK(zenith_low < zenith_high * 1e-2);
    CHECK(last_ratio > 2.0);  // sunset horizon: red over blue
}

TEST_CASE("the view across the horizon band is smooth for a sun at 85-100 deg zenith",
          "[atmosphere][horizon]") {
    // Upstream issues #6 (blocky dusk horizon) and #32 (white stripe at the horizon) show as
    // steps or spikes in the radiance as the view crosses the horizon. Sample the view zenith
    // every 0.02 deg over +-3 deg around the geometric horizon, from 1 m and from 1 km, on
    // both sides (sky; ground seen through the atmosphere), and bound the second difference
    // of log luminance: a smooth profile has |d2| ~ 1e-3..1e-2 at this spacing, a 10 % step
    // gives ~0.1. The 0.06 deg around the horizon itself, where sky meets ground (a real
    // edge), is excluded. Measured with the default tables: worst 0.05 (1 m) and 0.013
    // (1 km), just below the horizon.
    const auto& l = test::small_luts(2);
    const Sky sky(l);
    for (double altitude : {1.0, 1000.0}) {
        const glm::dvec3 cam = ground_camera(l, altitude);
        const double r = glm::length(cam);
        const double horizon = 180.0 - std::asin(l.model.bottom_radius / r) * 180.0 / kPi;
        for (double sun_zenith : {85.0, 90.0, 95.0, 100.0}) {
            const glm::dvec3 sun = direction_from_az_el(30.0, 90.0 - sun_zenith);
            std::vector<double> log_lum, zenith;
            for (double vz = horizon - 3.0; vz < horizon + 3.0; vz += 0.02) {
                const Rgb c = view_radiance(sky, cam, direction_from_az_el(0.0, 90.0 - vz), sun, false);
                log_lum.push_back(std::log(std::max(luminance(c), 1e-12)));
                zenith.push_back(vz);
            }
            double worst = 0.0, where = 0.0;
            for (std::size_t i = 1; i + 1 < log_lum.size(); ++i) {
                if (std::abs(zenith[i] - horizon) < 0.06) continue;
                const double d2 = std::abs(log_lum[i + 1] - 2.0 * log_lum[i] + log_lum[i - 1]);
                if (d2 > worst) {
                    worst = d2;
                    where = zenith[i] - horizon;
                }
            }
            INFO("altitude " << altitude << " m, sun zenith " << sun_zenith << ": worst |d2 log L| "
                             << worst << " at " << where << " deg from the horizon");
            CHECK(worst < 0.1);
        }
    }
}

TEST_CASE("build_luts is bit-identical for 1 and 2 threads", "[atmosphere][determinism]") {
    AtmosphereSettings s = test::small_atmosphere(2);
    AtmosphereLuts a, b;
    REQUIRE(build_luts(a, s, ExecContext(ExecSettings{1, 64, 0})).is_ok());
    REQUIRE(build_luts(b, s, ExecContext(ExecSettings{2, 16, 0})).is_ok());
    CHECK(a.transmittance == b.transmittance);
    CHECK(a.scattering == b.scattering);
    CHECK(a.single_mie == b.single_mie);
    CHECK(a.irradiance == b.irradiance);
}
