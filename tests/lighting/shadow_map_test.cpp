// The shadow map against closed forms on a synthetic scene (flat ground and a wall of known
// size), its fast filter against the tap-by-tap one, determinism; the clouds' shadow against
// Beer-Lambert.
#include <algorithm>

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include <sunshift/clouds/march.h>
#include <sunshift/clouds/noise.h>
#include <sunshift/clouds/volume.h>
#include <sunshift/lighting/cloud_shadow.h>
#include <sunshift/lighting/shadow_map.h>

#include "lighting/lighting_fixture.h"

using namespace sunshift;
using namespace sunshift::lighting;

namespace {

// Is the ground point p in the wall's shadow (the ray toward the sun meets the wall)?
bool wall_shadows(const test::SyntheticScene& s, const glm::dvec3& p, const glm::dvec3& sun) {
    if (!s.wall || std::fabs(sun.y) < 1e-9) return false;
    const double t = (s.wall_y - p.y) / sun.y;
    if (t <= 1e-6) return false;
    const glm::dvec3 q = p + t * sun;
    const bool notch = s.notch_half > 0 && std::fabs(q.x - s.notch_x) <= s.notch_half;
    return std::fabs(q.x) <= s.wall_half && q.z >= -s.eye_m && q.z <= s.wall_height - s.eye_m && !notch;
}

// Ground pixels (not the wall, not the sky): their reference shadow, 1 = shadowed, -1 = not ground.
std::vector<int> reference(const test::SyntheticScene& s, const SceneGeometry& g, const glm::dvec3& sun) {
    std::vector<int> ref(std::size_t(s.w) * std::size_t(s.h), -1);
    for (int y = 0; y < s.h; ++y)
        for (int x = 0; x < s.w; ++x) {
            if (!g.valid[std::size_t(y) * std::size_t(s.w) + std::size_t(x)]) continue;
            const float* q = g.position.pixel(x, y);
            if (std::fabs(q[2] + s.eye_m) > 1e-3) continue;  // a wall pixel or the far cap
            ref[std::size_t(y) * std::size_t(s.w) + std::size_t(x)] = wall_shadows(s, glm::dvec3(q[0], q[1], q[2]), sun) ? 1 : 0;
        }
    return ref;
}

struct Agreement {
    int compared = 0, agreed = 0, shadowed = 0;
};

// Compare visibility with the reference away from the reference's edges (5 x 5 window).
Agreement agreement(const test::SyntheticScene& s, const SceneGeometry& g, const ShadowMap& map, const std::vector<int>& ref) {
    Agreement a;
    for (int y = 2; y < s.h - 2; ++y)
        for (int x = 2; x < s.w - 2; ++x) {
            const int r = ref[std::size_t(y) * std::size_t(s.w) + std::size_t(x)];
            if (r < 0) continue;
            bool uniform = true;
            for (int dy = -2; dy <= 2 && uniform; ++dy)
                for (int dx = -2; dx <= 2; ++dx) {
                    const int q = ref[std::size_t(y + dy) * std::size_t(s.w) + std::size_t(x + dx)];
                    if (q >= 0 && q != r) uniform = false;
                }
            if (!uniform) continue;
            const float v = map.visibility(g.position.pixel(x, y), g.normal.pixel(x, y));
            ++a.compared;
            a.shadowed += r;
            if ((r == 1 && v < 0.1f) || (r == 0 && v > 0.9f)) ++a.agreed;
        }
    return a;
}

}  // namespace

TEST_CASE("shadow map: the wall's shadow falls where the geometry puts it, for suns in front, aside and behind",
          "[lighting][shadows]") {
    test::SyntheticScene s;
    s.build();
    const SceneGeometry g = reconstruct(s.depth, s.alpha, s.pinhole(), ExecContext());
    REQUIRE(!g.empty());
    struct Sun {
        double az, el;
        bool visible_shadow;
    };
    for (const Sun& sun : {Sun{0, 20, true}, Sun{45, 30, true}, Sun{-60, 15, true}, Sun{180, 20, false}, Sun{180, 60, false}}) {
        INFO("sun az " << sun.az << " el " << sun.el);
        const glm::dvec3 dir = direction_from_az_el(sun.az, sun.el);
        const ShadowMap map(g, dir, ShadowSettings{}, ExecContext());
        const std::vector<int> ref = reference(s, g, dir);
        const Agreement a = agreement(s, g, map, ref);
        REQUIRE(a.compared > 10000);
        CHECK(double(a.agreed) / a.compared > 0.995);
        // In front or aside, the shadow is on the visible ground; behind the camera, nothing new.
        if (sun.visible_shadow) CHECK(a.shadowed > 200);
        else CHECK(a.shadowed == 0);
    }
}

TEST_CASE("shadow map: the shadow's length is the wall's height over tan(elevation), within 2 pixels and a mesh cell",
          "[lighting][shadows]") {
    test::SyntheticScene s;
    s.build();
    const PinholeCamera cam = s.pinhole();
    const SceneGeometry g = reconstruct(s.depth, s.alpha, cam, ExecContext());
    for (double el : {35.0, 45.0, 60.0}) {
        INFO("elevation " << el);
        const glm::dvec3 sun = direction_from_az_el(0.0, el);
        const ShadowMap map(g, sun, ShadowSettings{}, ExecContext());
        // The shadow's near end on the ground along the centre line, y = wall - H / tan(e).
        const double y_end = s.wall_y - s.wall_height / std::tan(el * 3.14159265358979 / 180.0);
        double px, py;
        REQUIRE(cam.project(glm::normalize(glm::dvec3(0.0, y_end, -s.eye_m)), px, py));
        // Up the centre column from the bottom: the first ground pixel in shadow.
        const int x = s.w / 2;
        int first = -1;
        for (int y = s.h - 1; y >= 0; --y) {
            if (!g.valid[std::size_t(y) * std::size_t(s.w) + std::size_t(x)]) continue;
            if (map.visibility(g.position.pixel(x, y), g.normal.pixel(x, y)) < 0.5f) {
                first = y;
                break;
            }
        }
        REQUIRE(first >= 0);
        // The mesh joins every grid_step-th pixel: the wall's top may sit one cell (grid_step
        // pixels of the wall, wall_y / focal metres each) low, which shortens the shadow by that
        // over tan(e); in pixels of the ground at the shadow's end, plus 2.
        const double focal = 0.5 * s.h / std::tan(0.5 * s.camera.vfov_deg * 3.14159265358979 / 180.0);
        const double cell_m = ShadowSettings{}.grid_step * s.wall_y / focal / std::tan(el * 3.14159265358979 / 180.0);
        double px2, py2;
        REQUIRE(cam.project(glm::normalize(glm::dvec3(0.0, y_end + 0.1, -s.eye_m)), px2, py2));
        const double bound = 2.0 + cell_m * std::fabs(py2 - py) / 0.1;
        INFO("shadow ends at row " << first << ", expected " << py << " +- " << bound);
        CHECK(std::fabs((first + 0.5) - py) <= bound);
        CHECK(bound < 12.0);
    }
}

TEST_CASE("shadow map: the fast filter equals the tap-by-tap PCF, and the same bits for any thread count",
          "[lighting][shadows][determinism]") {
    test::SyntheticScene s;
    s.build();
    const SceneGeometry g = reconstruct(s.depth, s.alpha, s.pinhole(), ExecContext());
    const glm::dvec3 sun = direction_from_az_el(30.0, 18.0);
    const ShadowMap m1(g, sun, ShadowSettings{}, ExecContext(ExecSettings{1, 64, 0}));
    const ShadowMap m2(g, sun, ShadowSettings{}, ExecContext(ExecSettings{2, 16, 0}));
    REQUIRE(m1.width() == m2.width());
    const ImageF i1 = m1.image(), i2 = m2.image();
    CHECK(std::equal(i1.data().begin(), i1.data().end(), i2.data().begin()));
    CHECK(m1.triangles() == m2.triangles());
    double worst = 0;
    int n = 0;
    for (int y = 0; y < s.h; y += 3)
        for (int x = 0; x < s.w; x += 3) {
            if (!g.valid[std::size_t(y) * std::size_t(s.w) + std::size_t(x)]) continue;
            const float* p = g.position.pixel(x, y);
            const float* nn = g.normal.pixel(x, y);
            worst = std::max(worst, double(std::fabs(m1.visibility(p, nn) - m1.visibility_taps(p, nn))));
            ++n;
        }
    REQUIRE(n > 1000);
    CHECK(worst < 1e-5);
}

TEST_CASE("shadow map: bad geometry builds an empty map that lights everything", "[lighting][shadows][bad]") {
    const PinholeCamera cam(CameraSettings{}, 64, 48);
    // All sky: no surface points.
    const SceneGeometry none = reconstruct(ImageF(64, 48, 1, 1e6f), ImageF(64, 48, 1, 1.0f), cam, ExecContext());
    CHECK(none.empty());
    const ShadowMap map(none, direction_from_az_el(0, 10), ShadowSettings{}, ExecContext());
    const float p[3] = {0, 10, -1};
    CHECK(map.visibility(p) == 1.0f);
    // NaN and negative depths are not surfaces.
    ImageF bad(64, 48, 1, std::nanf(""));
    bad.at(3, 40, 0) = -5.0f;
    CHECK(reconstruct(bad, ImageF(64, 48, 1, 0.0f), cam, ExecContext()).empty());
}

namespace {

// A structureless cloud slab (shape 1 everywhere), as the plan lights the photo's clouds.
clouds::CloudNoise slab_noise() { return clouds::CloudNoise(clouds::structureless_noise(), ExecContext()); }

}  // namespace

TEST_CASE("cloud shadows: Beer-Lambert through the layer, the map against a fine march", "[lighting][clouds][shadows]") {
    const clouds::CloudNoise noise = slab_noise();
    const double R = 6360000.0, alt = 10.0;
    clouds::CloudVolumeSettings vs;
    vs.detail_distance_m = 0;
    const clouds::CloudVolume vol(noise, vs, R, alt);
    const clouds::CoverageField full(1.0f), half(0.6f);
    const glm::dvec3 zenith(0, 0, 1), low = direction_from_az_el(20, 25);
    const std::vector<CloudCaster> casters{{&vol, &full}};
    // Overhead: the optical depth is sigma_t times the integral of the profile through the
    // shell (the slab's shape is 1), by a fine quadrature of the volume's own profile.
    double integral = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double h = vs.base_m + (i + 0.5) * (vs.top_m - vs.base_m) / n;
        integral += vol.profile(vol.shell_fraction(float(h))) * (vs.top_m - vs.base_m) / n;
    }
    const double tau_zenith = CloudShadowMap::optical_depth(casters, glm::dvec3(0.0), zenith, R, alt, 256, 1e5);
    CHECK(tau_zenith == Approx(vs.extinction * integral).epsilon(0.01));
    // Beer-Lambert: twice the extinction, twice the optical depth.
    clouds::CloudVolumeSettings vs2 = vs;
    vs2.extinction *= 2;
    const clouds::CloudVolume vol2(noise, vs2, R, alt);
    const double tau2 = CloudShadowMap::optical_depth({{&vol2, &full}}, glm::dvec3(0.0), zenith, R, alt, 256, 1e5);
    CHECK(tau2 == Approx(2 * tau_zenith).epsilon(1e-5));
    // The map (32 steps, bilinear) against the fine march, at points under the layer, for a
    // thin layer (coverage 0.6, a hundredth of the extinction) whose shadow is grey, not black.
    clouds::CloudVolumeSettings vs_thin = vs;
    vs_thin.extinction = 0.0004;
    const clouds::CloudVolume vol_thin(noise, vs_thin, R, alt);
    const std::vector<CloudCaster> thin{{&vol_thin, &half}};
    std::vector<glm::vec3> fit{{-3000, -3000, -2}, {3000, 3000, -2}, {0, 0, 0}};
    ShadowSettings st;
    const CloudShadowMap map(thin, low, fit, R, alt, st, ExecContext());
    REQUIRE(!map.empty());
    for (const glm::vec3& p : {glm::vec3(0, 0, -2), glm::vec3(1200, -800, -2), glm::vec3(-2500, 2000, 5)}) {
        const float q[3] = {p.x, p.y, p.z};
        const double t_ref = std::exp(-CloudShadowMap::optical_depth(thin, glm::dvec3(p), low, R, alt, 256, st.cloud_max_path_m));
        INFO("point " << p.x << " " << p.y << " ref T " << t_ref);
        CHECK(t_ref > 0.01);
        CHECK(t_ref < 0.99);
        CHECK(map.transmittance(q) == Approx(t_ref).margin(0.02));
    }
    // No casters: no shadow.
    const CloudShadowMap empty({}, low, fit, R, alt, st, ExecContext());
    const float q[3] = {0, 0, 0};
    CHECK(empty.transmittance(q) == 1.0f);
}
