// Horizon estimation and the camera that reproduces it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/camera.h>

using namespace sunshift;
using namespace sunshift::analysis;

namespace {
SkyBorder border_from(int w, const std::function<double(double)>& f) {
    SkyBorder b;
    b.found = true;
    for (int x = 0; x < w; ++x) b.rows.push_back(int(std::lround(f(x + 0.5))));
    return b;
}
}  // namespace

TEST_CASE("a straight tilted sky border is the horizon: its angle is recovered", "[analysis][horizon]") {
    const int w = 640, h = 480;
    for (const double deg : {-12.0, -2.5, 0.0, 7.0, 20.0}) {
        INFO("theta " << deg);
        const double a = std::tan(deg * M_PI / 180.0);
        const SkyBorder b = border_from(w, [&](double x) { return 240.0 + a * (x - 320.0); });
        const Horizon hz = estimate_horizon(b, w, h, HorizonSettings{});
        CHECK(hz.method == "line");
        CHECK(hz.theta_deg == Approx(deg).margin(0.15));
        // rho: the line passes through the image centre here.
        CHECK(hz.rho_px == Approx(0.0).margin(1.0));
        CHECK(hz.y_left_px == Approx(240.0 - a * 320.0).margin(1.0));
        CHECK(hz.y_right_px == Approx(240.0 + a * 320.0).margin(1.0));
    }
}

TEST_CASE("a steeply rolled horizon (50-58 degrees) leaving through the top and bottom is found", "[analysis][horizon]") {
    // A UAV banking: the line crosses the frame from the top edge to the bottom edge, so the
    // columns beyond its ends are all sky or all ground (border at 0 or at the bottom).
    const int w = 480, h = 480;
    for (const double deg : {50.0, -50.0, 58.0}) {
        INFO("theta " << deg);
        const double a = std::tan(deg * M_PI / 180.0);
        const SkyBorder b = border_from(w, [&](double x) { return std::clamp(240.0 + a * (x - 240.0), 0.0, double(h)); });
        const Horizon hz = estimate_horizon(b, w, h, HorizonSettings{});
        CHECK(hz.method == "line");
        CHECK(hz.theta_deg == Approx(deg).margin(0.3));
        CHECK(hz.rho_px == Approx(0.0).margin(1.5));
    }
    // A short steep flank (a mountain's side over a quarter of the width) is no horizon.
    const SkyBorder flank = border_from(w, [&](double x) {
        return x < 120.0 ? 100.0 + 1.5 * x : 280.0 + 40.0 * std::sin(x / 9.0);
    });
    const Horizon hf = estimate_horizon(flank, w, h, HorizonSettings{});
    CHECK(std::fabs(hf.theta_deg) < 40.0);
    // Beyond the largest roll the fit may return (60 degrees), a line is a skyline.
    const double a70 = std::tan(70.0 * M_PI / 180.0);
    const SkyBorder steep = border_from(w, [&](double x) { return std::clamp(240.0 + a70 * (x - 240.0), 0.0, double(h)); });
    CHECK(estimate_horizon(steep, w, h, HorizonSettings{}).method != "line");
}

TEST_CASE("a bumpy rolled tree line (50 degrees, +-2 % of the height) is a line but a ridge is not", "[analysis][horizon]") {
    // Too bumpy for the tight tolerance (0.6 % of the height), straight enough for the loose
    // one (2.5 %, 80 % of the columns).
    const int w = 480, h = 480;
    for (const double deg : {50.0, -35.0, 12.0}) {
        INFO("theta " << deg);
        const double a = std::tan(deg * M_PI / 180.0);
        const SkyBorder b = border_from(w, [&](double x) {
            return std::clamp(240.0 + a * (x - 240.0) + 9.0 * std::sin(x / 7.0), 0.0, double(h));
        });
        const Horizon hz = estimate_horizon(b, w, h, HorizonSettings{});
        CHECK(hz.method == "line");
        CHECK(hz.theta_deg == Approx(deg).margin(1.0));
    }
    // A mountain ridge falling across the frame with peaks of 8 % of the height stays a level
    // skyline.
    const SkyBorder ridge = border_from(w, [&](double x) { return 150.0 + 0.3 * x + 40.0 * std::fabs(std::sin(x / 40.0)); });
    const Horizon hr = estimate_horizon(ridge, w, h, HorizonSettings{});
    CHECK(hr.method == "skyline");
    CHECK(hr.theta_deg == 0.0);
}

TEST_CASE("a slightly rolled plain's edge (3-8 degrees, +-1 % of the height) is a line, a sloping tree skyline is not", "[analysis][horizon]") {
    // Hedges and field edges a few kilometres off: too bumpy for the tight band (0.6 % of the
    // height), inside the medium one (1.25 %) everywhere, and rolled less than the loose
    // test's minimum (8 degrees). Two UAV dev frames (-6.7 and 7.8 degrees) were levelled.
    const int w = 480, h = 480;
    for (const double deg : {-6.7, 3.0, 7.8}) {
        INFO("theta " << deg);
        const double a = std::tan(deg * M_PI / 180.0);
        const SkyBorder b = border_from(w, [&](double x) { return 280.0 + a * (x - 240.0) + 4.5 * std::sin(x / 5.0); });
        HorizonSettings tight_only;
        tight_only.medium_line_support = 1.0;
        tight_only.medium_line_tolerance = 1e-4;
        CHECK(estimate_horizon(b, w, h, tight_only).method == "skyline");  // the tight test alone levels it
        const Horizon hz = estimate_horizon(b, w, h, HorizonSettings{});
        CHECK(hz.method == "line");
        CHECK(hz.theta_deg == Approx(deg).margin(0.5));
        CHECK(0.5 * (hz.y_left_px + hz.y_right_px) == Approx(280.0).margin(2.0));
        CHECK(hz.confidence < 0.86);  // below a tight line's 0.5 + 0.5 support
        CHECK(hz.confidence > 0.8);
    }
    // Trees on a gentle slope: irregular crowns up to 5 % of the height on a 5-degree rise
    // stay a level skyline (the medium band holds too few columns, the loose one is rolled
    // too little).
    const double a5 = std::tan(5.0 * M_PI / 180.0);
    const SkyBorder trees = border_from(w, [&](double x) {
        return 260.0 + a5 * (x - 240.0) - 14.0 * std::fabs(std::sin(x / 23.0)) - 10.0 * std::fabs(std::sin(x / 9.3));
    });
    const Horizon ht = estimate_horizon(trees, w, h, HorizonSettings{});
    CHECK(ht.method == "skyline");
    CHECK(ht.theta_deg == 0.0);
}

TEST_CASE("an irregular skyline gives a level horizon through its lowest sky", "[analysis][horizon]") {
    const int w = 640, h = 480;
    const SkyBorder b = border_from(w, [](double x) { return 150.0 + 60.0 * std::fabs(std::sin(x / 50.0)); });
    const Horizon hz = estimate_horizon(b, w, h, HorizonSettings{});
    CHECK(hz.method == "skyline");
    CHECK(hz.theta_deg == 0.0);
    CHECK(hz.y_left_px >= 200.0);
    CHECK(hz.y_left_px <= 211.0);
}

TEST_CASE("horizon overrides: two points, or angle and height", "[analysis][horizon]") {
    const int w = 800, h = 600;
    HorizonSettings s;
    s.x1 = 0.0; s.y1 = 300.0; s.x2 = 800.0; s.y2 = 350.0;
    const Horizon a = estimate_horizon(SkyBorder{}, w, h, s);
    CHECK(a.method == "override");
    CHECK(a.theta_deg == Approx(std::atan2(50.0, 800.0) * 180 / M_PI));
    CHECK(a.y_left_px == Approx(300.0));
    CHECK(a.y_right_px == Approx(350.0));
    CHECK(a.rho_px == Approx(25.0 * std::cos(std::atan2(50.0, 800.0))));
    HorizonSettings t;
    t.angle_deg = -5.0;
    t.height_px = 200.0;
    const Horizon b = estimate_horizon(SkyBorder{}, w, h, t);
    CHECK(b.theta_deg == Approx(-5.0));
    CHECK(0.5 * (b.y_left_px + b.y_right_px) == Approx(200.0));
}

TEST_CASE("the camera from the horizon renders the horizon on the same line", "[analysis][horizon]") {
    // Project horizontal world directions through the derived camera: they must land on
    // the horizon line (perpendicular distance under 0.05 px).
    const int w = 1200, h = 800;
    for (const double theta : {-15.0, 0.0, 4.0})
        for (const double height : {150.0, 400.0, 700.0}) {
            const double t = theta * M_PI / 180;
            const Horizon hz = horizon_from_points(0, height - 600 * std::tan(t), w, height + 600 * std::tan(t), w, h);
            const CameraEstimate c = camera_from_horizon(hz, w, h, 60.0);
            CameraSettings cs;
            cs.vfov_deg = 60.0;
            cs.roll_deg = c.roll_deg;
            cs.pitch_deg = c.pitch_deg;
            const PinholeCamera cam(cs, w, h);
            int projected = 0;
            for (double az = -40; az <= 40; az += 5) {
                double px, py;
                if (!cam.project(direction_from_az_el(az, 0.0), px, py)) continue;
                const double d = -std::sin(t) * (px - 0.5 * w) + std::cos(t) * (py - 0.5 * h) - hz.rho_px;
                INFO("theta " << theta << " height " << height << " az " << az);
                CHECK(std::fabs(d) < 0.05);
                ++projected;
            }
            CHECK(projected > 5);
        }
}

TEST_CASE("horizon confidence: override 1, a line above a skyline, a sky-only guess low, none 0", "[analysis][horizon]") {
    const int w = 640, h = 480;
    const Horizon line = estimate_horizon(border_from(w, [](double x) { return 240.0 + 0.1 * x; }), w, h, HorizonSettings{});
    const Horizon skyline = estimate_horizon(
        border_from(w, [](double x) { return 150.0 + 60.0 * std::fabs(std::sin(x / 50.0)); }), w, h, HorizonSettings{});
    const Horizon sky_only = estimate_horizon(border_from(w, [&](double) { return double(h); }), w, h, HorizonSettings{});
    const Horizon none = estimate_horizon(border_from(w, [](double) { return 0.0; }), w, h, HorizonSettings{});
    HorizonSettings o;
    o.angle_deg = 3.0;
    o.height_px = 200.0;
    const Horizon over = estimate_horizon(border_from(w, [](double) { return 100.0; }), w, h, o);
    REQUIRE(line.method == "line");
    REQUIRE(skyline.method == "skyline");
    REQUIRE(sky_only.method == "sky_only");
    REQUIRE(none.method == "none");
    CHECK(over.confidence == 1.0);
    CHECK(line.confidence >= 0.9);
    CHECK(skyline.confidence < line.confidence);
    CHECK(sky_only.confidence < skyline.confidence);
    CHECK(sky_only.confidence > 0.0);
    CHECK(none.confidence == 0.0);
}
