// Pinhole camera geometry.
#include <sunshift/core/camera.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace sunshift {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

glm::dvec3 direction_from_az_el(double az, double el) {
    const double a = az * kDeg, e = el * kDeg;
    return {std::sin(a) * std::cos(e), std::cos(a) * std::cos(e), std::sin(e)};
}

PinholeCamera::PinholeCamera(const CameraSettings& s, int width, int height)
    : m_width(width), m_height(height), m_tan_half_v(std::tan(0.5 * s.vfov_deg * kDeg)) {
    m_forward = direction_from_az_el(s.yaw_deg, s.pitch_deg);
    // Unrolled right is horizontal (azimuth yaw + 90); up completes the frame.
    const glm::dvec3 right0 = direction_from_az_el(s.yaw_deg + 90.0, 0.0);
    const glm::dvec3 up0 = glm::cross(right0, m_forward);
    // Roll about the view axis: positive roll turns the camera counter-clockwise.
    const double c = std::cos(s.roll_deg * kDeg), sn = std::sin(s.roll_deg * kDeg);
    m_right = c * right0 + sn * up0;
    m_up = -sn * right0 + c * up0;
}

glm::dvec3 PinholeCamera::direction(double px, double py) const {
    const double aspect = double(m_width) / m_height;
    const double x = (2.0 * px / m_width - 1.0) * m_tan_half_v * aspect;
    const double y = (1.0 - 2.0 * py / m_height) * m_tan_half_v;
    return glm::normalize(m_forward + x * m_right + y * m_up);
}

bool PinholeCamera::project(const glm::dvec3& dir, double& px, double& py) const {
    const double z = glm::dot(dir, m_forward);
    if (z <= 1e-12) return false;
    const double aspect = double(m_width) / m_height;
    const double x = glm::dot(dir, m_right) / z / (m_tan_half_v * aspect);
    const double y = glm::dot(dir, m_up) / z / m_tan_half_v;
    px = (x + 1.0) * 0.5 * m_width;
    py = (1.0 - y) * 0.5 * m_height;
    return true;
}

}  // namespace sunshift
