// Pinhole camera: pixel <-> direction both ways, the centre ray, roll and pitch.
#include <catch2/catch.hpp>

#include <cmath>

#include <glm/geometric.hpp>

#include <sunshift/core/camera.h>

using namespace sunshift;

TEST_CASE("pixel -> direction -> pixel round-trips: the centre looks forward", "[core][camera]") {
    CameraSettings s;
    s.vfov_deg = 80;
    s.pitch_deg = 12;
    s.roll_deg = -7;
    s.yaw_deg = 33;
    const PinholeCamera cam(s, 640, 480);
    const glm::dvec3 c = cam.direction(320, 240);
    CHECK(glm::dot(c, direction_from_az_el(33, 12)) == Approx(1.0).epsilon(1e-12));
    for (double px : {0.5, 100.0, 639.5})
        for (double py : {0.5, 240.0, 479.5}) {
            double qx, qy;
            REQUIRE(cam.project(cam.direction(px, py), qx, qy));
            CHECK(qx == Approx(px).margin(1e-9));
            CHECK(qy == Approx(py).margin(1e-9));
        }
    // The top and bottom edges of the centre column are vfov apart.
    const double angle = std::acos(glm::dot(cam.direction(320, 0), cam.direction(320, 480)));
    CHECK(angle * 180.0 / 3.14159265358979 == Approx(80.0).epsilon(1e-9));
    double qx, qy;
    CHECK_FALSE(cam.project(-c, qx, qy));
}

TEST_CASE("a level camera puts the horizon on the middle row: roll tilts it", "[core][camera]") {
    CameraSettings s;
    const PinholeCamera level(s, 400, 300);
    double px, py;
    REQUIRE(level.project(direction_from_az_el(20, 0), px, py));
    CHECK(py == Approx(150.0).margin(1e-9));
    s.roll_deg = 10;
    const PinholeCamera rolled(s, 400, 300);
    double lx, ly, rx, ry;
    REQUIRE(rolled.project(direction_from_az_el(-20, 0), lx, ly));
    REQUIRE(rolled.project(direction_from_az_el(20, 0), rx, ry));
    // Positive roll turns the camera counter-clockwise: the horizon descends to the right.
    CHECK(ry > ly);
    // Pitching up moves the horizon down the image.
    s.roll_deg = 0;
    s.pitch_deg = 10;
    REQUIRE(PinholeCamera(s, 400, 300).project(direction_from_az_el(0, 0), px, py));
    CHECK(py > 150.0);
}
