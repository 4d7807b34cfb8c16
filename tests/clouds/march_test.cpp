// The cloud volume and its ray march (src/clouds/volume.cpp, march.cpp): Beer-Lambert
// against a slow double-precision integral, the phase function's normalisation, the light of
// the atmosphere in the cloud, and cloud lighting properties (a low sun warms the cloud, a
// thick cloud in front of the sun darkens its base).
#include <cmath>

#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/sky.h>
#include <sunshift/clouds/march.h>

#include "atmosphere/atmosphere_fixture.h"

using namespace sunshift;
using namespace sunshift::clouds;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Noise whose shape is 1 everywhere (R = G = B = A = 1: b = (1 + 1 - 1) / (2 - 1) = 1), so
// the density is the height profile alone.
const CloudNoise& constant_noise() {
    static const CloudNoise n(structureless_noise(), ExecContext());
    return n;
}

const CloudNoise& real_noise() {
    static const CloudNoise n = [] {
        NoiseTextures t;
        REQUIRE(generate_noise(t, NoiseSettings{}, ExecContext()).is_ok());
        return CloudNoise(t, ExecContext());
    }();
    return n;
}

glm::dvec3 dir_az_el(double az, double el) { return direction_from_az_el(az, el); }

}  // namespace

TEST_CASE("Henyey-Greenstein integrates to 1 over the sphere", "[clouds][march]") {
    for (float g : {0.0f, 0.8f, -0.5f, 0.3f}) {
        double sum = 0;
        const int n = 200000;
        for (int i = 0; i < n; ++i) {
            const double mu = -1.0 + 2.0 * (i + 0.5) / n;
            sum += henyey_greenstein(float(mu), g) * 2.0 * kPi * (2.0 / n);
        }
        INFO("g " << g);
        CHECK(sum == Approx(1.0).epsilon(2e-3));
    }
}

TEST_CASE("Beer-Lambert through the cloud shell matches the double-precision integral", "[clouds][march]") {
    // Density = profile(f) (constant noise, coverage 1, no detail, no fade): the march's
    // transmittance must be exp(-sigma integral of the density along the ray), the integral
    // taken here with 200 000 midpoint steps in double.
    CloudVolumeSettings s;
    s.extinction = 4e-4;
    s.detail_distance_m = 0;
    const atmosphere::Sky sky(test::default_luts());
    const double R = sky.luts().model.bottom_radius;
    const CloudVolume vol(constant_noise(), s, R, 10.0);
    const CloudLight light(sky, s, dir_az_el(0, 40), 1.0, ExecContext());
    const CoverageField full(1.0f);
    MarchInput in;
    in.volume = &vol;
    in.lights[0] = &light;
    in.light_coverage = &full;
    in.fade = false;
    for (double el : {90.0, 30.0, 8.0}) {
        const glm::dvec3 d = dir_az_el(20, el);
        const double dir[3] = {d.x, d.y, d.z};
        double t0, t1;
        REQUIRE(vol.shell_span(dir, t0, t1));
        double tau = 0;
        const int n = 200000;
        for (int i = 0; i < n; ++i) {
            const double t = t0 + (t1 - t0) * (i + 0.5) / n;
            const float p[3] = {float(d.x * t), float(d.y * t), float(d.z * t)};
            const float f = vol.shell_fraction(vol.height(p));
            tau += s.extinction * vol.profile(f) * (t1 - t0) / n;
        }
        MarchResult r;
        march(in, dir, 1.0f, 0.5f, r);
        INFO("elevation " << el << ": optical depth " << tau << ", march T " << r.transmittance << " vs "
                          << std::exp(-tau));
        REQUIRE(tau > 0.2);
        // Within 2 % of the optical depth (64-128 midpoint steps over a smooth profile).
        CHECK(-std::log(r.transmittance) == Approx(tau).epsilon(0.02));
        // The depth lies inside the shell's span.
        CHECK(r.depth_m > t0);
        CHECK(r.depth_m < t1);
    }
}

TEST_CASE("a ray below the horizon or of zero coverage meets no cloud", "[clouds][march]") {
    CloudVolumeSettings s;
    const atmosphere::Sky sky(test::default_luts());
    const CloudVolume vol(constant_noise(), s, sky.luts().model.bottom_radius, 10.0);
    const CloudLight light(sky, s, dir_az_el(0, 40), 1.0, ExecContext());
    const CoverageField none(0.0f);
    MarchInput in;
    in.volume = &vol;
    in.lights[0] = &light;
    in.light_coverage = &none;
    MarchResult r;
    const glm::dvec3 down = dir_az_el(0, -5);
    const double d1[3] = {down.x, down.y, down.z};
    march(in, d1, 1.0f, 0.5f, r);
    CHECK(r.transmittance == 1.0f);
    CHECK(r.radiance[0][0] == 0.0f);
    const glm::dvec3 up = dir_az_el(0, 30);
    const double d2[3] = {up.x, up.y, up.z};
    march(in, d2, 0.0f, 0.5f, r);
    CHECK(r.transmittance == 1.0f);
    CHECK(r.radiance[0][1] == 0.0f);
}

TEST_CASE("the atmosphere's sunlight in the cloud layer reddens and fades as the sun sets", "[clouds][march]") {
    CloudVolumeSettings s;
    const atmosphere::Sky sky(test::default_luts());
    const CloudLight light(sky, s, dir_az_el(0, 40), 1.0, ExecContext());
    float sun_hi[3], sky_hi[3], sun_lo[3], sky_lo[3];
    light.at(2500.0f, 0.9f, sun_hi, sky_hi);
    light.at(2500.0f, 0.02f, sun_lo, sky_lo);
    CHECK(sun_lo[1] < 0.5f * sun_hi[1]);
    CHECK(sun_lo[0] / sun_lo[2] > 2.0f * sun_hi[0] / sun_hi[2]);
    CHECK(sky_lo[1] < sky_hi[1]);
    // Far below the horizon there is no direct sun.
    light.at(2500.0f, -0.25f, sun_lo, sky_lo);
    CHECK(sun_lo[1] < 1e-3f * sun_hi[1]);
}

TEST_CASE("a sunset sun makes a cloud's underside warmer than at noon", "[clouds][march]") {
    // A view ray 20 degrees up into cumulus; the sun at 60 degrees and at 2 degrees behind it:
    // the cloud's red / blue rises by more than half.
    CloudVolumeSettings s;
    const atmosphere::Sky sky(test::default_luts());
    const CloudVolume vol(real_noise(), s, sky.luts().model.bottom_radius, 10.0);
    const CoverageField full(1.0f);
    double rb[2];
    int k = 0;
    for (double sun_el : {60.0, 2.0}) {
        const CloudLight light(sky, s, dir_az_el(0, sun_el), 1.0, ExecContext());
        MarchInput in;
        in.volume = &vol;
        in.lights[0] = &light;
        in.light_coverage = &full;
        double r = 0, b = 0;
        for (int i = 0; i < 16; ++i) {  // a few rays: the noise varies
            const glm::dvec3 d = dir_az_el(-30 + 4 * i, 20);
            const double dir[3] = {d.x, d.y, d.z};
            MarchResult m;
            march(in, dir, 1.0f, 0.5f, m);
            r += m.radiance[0][0];
            b += m.radiance[0][2];
        }
        REQUIRE(b > 0);
        rb[k++] = r / b;
    }
    INFO("red / blue at noon " << rb[0] << ", at sunset " << rb[1]);
    CHECK(rb[1] > 1.5 * rb[0]);
}

TEST_CASE("a thick cloud in front of the sun darkens its base and lets less sun through", "[clouds][march]") {
    // Looking at the sun (30 degrees up) through a sheet of constant density: 300 m thick it
    // glows (forward scattering), 4500 m thick its base is dark.
    const atmosphere::Sky sky(test::default_luts());
    const glm::dvec3 sun = dir_az_el(0, 30);
    const CoverageField full(1.0f);
    const double dir[3] = {sun.x, sun.y, sun.z};
    MarchResult thin, thick;
    for (double top : {1800.0, 6000.0}) {
        CloudVolumeSettings s;
        s.top_m = top;
        s.type = 0.0;
        s.extinction = 0.004;
        s.detail_distance_m = 0;
        const CloudVolume vol(constant_noise(), s, sky.luts().model.bottom_radius, 10.0);
        const CloudLight light(sky, s, sun, 1.0, ExecContext());
        MarchInput in;
        in.volume = &vol;
        in.lights[0] = &light;
        in.light_coverage = &full;
        march(in, dir, 1.0f, 0.5f, top < 2000 ? thin : thick);
    }
    INFO("thin: T " << thin.transmittance << ", L " << thin.radiance[0][1] << "; thick: T " << thick.transmittance
                    << ", L " << thick.radiance[0][1]);
    CHECK(thick.transmittance < thin.transmittance);
    CHECK(thick.radiance[0][1] < 0.5f * thin.radiance[0][1]);
}

TEST_CASE("cloud volume settings out of range are refused", "[clouds][march][bad-input]") {
    CloudVolumeSettings s;
    CHECK(validate(s).is_ok());
    s.top_m = s.base_m + 10;
    CHECK(validate(s).code() == StatusCode::invalid_argument);
    s = CloudVolumeSettings{};
    s.type = 1.5;
    CHECK(validate(s).code() == StatusCode::invalid_argument);
    s = CloudVolumeSettings{};
    s.steps = 4;
    CHECK(validate(s).code() == StatusCode::invalid_argument);
    s = CloudVolumeSettings{};
    s.g_forward = 1.0;
    CHECK(validate(s).code() == StatusCode::invalid_argument);
}
