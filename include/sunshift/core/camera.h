// Camera: the pinhole model shared by analysis and rendering, and pixel <-> direction maps.
//
// World frame at the camera: +z is up (the zenith), +y is the horizontal reference direction
// (azimuth 0), +x is azimuth 90 degrees; azimuth grows from +y towards +x. The camera looks
// along azimuth `yaw_deg` and elevation `pitch_deg` and is rolled by `roll_deg` about its
// view axis (positive roll turns the image content clockwise, i.e. the camera
// counter-clockwise). Image y grows downwards; pixel (x, y) has its centre at (x+.5, y+.5).
#pragma once

#include <glm/vec3.hpp>

namespace sunshift {

struct CameraSettings {
    double vfov_deg = 80.0;  ///< vertical field of view, (0, 179); 80 as in the paper
    double pitch_deg = 0.0;  ///< view elevation above the horizon, [-90, 90]
    double roll_deg = 0.0;   ///< rotation about the view axis, [-180, 180]
    double yaw_deg = 0.0;    ///< view azimuth, degrees
};

class PinholeCamera {
public:
    PinholeCamera(const CameraSettings& settings, int width, int height);

    /// Unit world direction through the image point (px, py) in pixels (centre of pixel
    /// (x, y) is (x + 0.5, y + 0.5)).
    glm::dvec3 direction(double px, double py) const;
    /// Image point of a world direction; false if it is behind the camera.
    bool project(const glm::dvec3& dir, double& px, double& py) const;

    const glm::dvec3& forward() const { return m_forward; }
    const glm::dvec3& right() const { return m_right; }
    const glm::dvec3& up() const { return m_up; }

private:
    int m_width, m_height;
    double m_tan_half_v;  // tan(vfov / 2)
    glm::dvec3 m_forward, m_right, m_up;
};

/// Direction of azimuth / elevation (degrees) in the world frame above.
glm::dvec3 direction_from_az_el(double azimuth_deg, double elevation_deg);

}  // namespace sunshift
