// The camera's heading from the photo's sun (include/sunshift/sun/heading.h).
#include <sunshift/sun/heading.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <sunshift/core/camera.h>

namespace sunshift::sun {

void camera_angles_of_pixel(const analysis::Scene& sc, double x, double y, double& az, double& el) {
    // The plan's camera (render/plan/plan.cpp): yaw 0, so world azimuth = camera-relative.
    CameraSettings cs;
    cs.vfov_deg = sc.camera.vfov_deg;
    cs.pitch_deg = sc.camera.pitch_deg;
    cs.roll_deg = sc.camera.roll_deg;
    const PinholeCamera camera(cs, sc.width, sc.height);
    const glm::dvec3 d = camera.direction(x, y);
    constexpr double kDeg = std::numbers::pi / 180.0;
    el = std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg;
    az = std::atan2(d.x, d.y) / kDeg;
}

Status parse_exif_time(const std::string& datetime, const std::string& offset, CivilTime& out) {
    int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
    char tail = 0;
    if (std::sscanf(datetime.c_str(), "%d:%d:%d %d:%d:%d%c", &y, &mo, &d, &h, &mi, &s, &tail) != 6)
        return Status::bad_input("EXIF time '" + datetime + "': want YYYY:MM:DD HH:MM:SS");
    char iso[64];
    std::snprintf(iso, sizeof iso, "%04d-%02d-%02dT%02d:%02d:%02d", y, mo, d, h, mi, s);
    return parse_iso8601(std::string(iso) + offset, out);
}

Status calibrate_heading(const analysis::Scene& sc, const CivilTime& capture, const Observer& place, double& heading,
                         SolarPosition* at_capture) {
    if (!sc.sun.present)
        return Status::bad_input("the photo's sun is needed to find the camera's heading: click it (--sun X,Y) or "
                                 "give --heading");
    double az_cam = 0, el_cam = 0;
    camera_angles_of_pixel(sc, sc.sun.x, sc.sun.y, az_cam, el_cam);
    SolarPosition p;
    SUNSHIFT_RETURN_IF_ERROR(solar_position(capture, place, std::numeric_limits<double>::quiet_NaN(), 0.0, p));
    heading = std::fmod(p.azimuth_deg - az_cam + 720.0, 360.0);
    if (at_capture) *at_capture = p;
    return Status::ok();
}

}  // namespace sunshift::sun
