// Rendering a sky image with no photograph: `sunshift sky`.
#pragma once

#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/camera.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

#include <vector>

namespace sunshift::atmosphere {

enum class Projection {
    pinhole,  ///< CameraSettings (vfov, pitch, roll, yaw)
    /// Lat-long environment map: column centre = azimuth 0, azimuth grows to the right,
    /// left edge -180 deg, right edge +180 deg; row 0 = zenith, last row = nadir.
    equirect,
    /// All-sky fisheye looking up, equidistant: the image circle is the horizon, the centre
    /// the zenith, azimuth 0 at the top and azimuth 90 to the left (as seen from below).
    fisheye,
};

struct SkyRenderSettings {
    int width = 1024;
    int height = 512;
    Projection projection = Projection::equirect;
    CameraSettings camera;          ///< pinhole only
    double sun_elevation_deg = 30.0;  ///< [-90, 90]
    double sun_azimuth_deg = 0.0;
    double altitude_m = 0.0;        ///< camera altitude above the ground, [0, 1e5]
    bool sun_disk = true;
    double sun_size_scale = 1.0;    ///< (0, 50]
    /// Evaluate the LUTs at every pixel (slow reference path) instead of through the
    /// per-frame sky-view table (SkyViewTable below).
    bool exact = false;
};

/// The radiance of every view direction for one camera position and sun direction,
/// tabulated once per frame so that pixels cost one bilinear lookup (the "sky-view LUT" of
/// Hillaire 2020 on top of Bruneton's tables). The sky is symmetric about the sun's vertical
/// plane, so the table covers the relative azimuth phi in [0, pi], indexed by
/// u = sin(phi / 2) (fine near the sun's Mie peak); rows index the sine of the elevation
/// relative to the geometric horizon with a square-root law, half for the sky and half for
/// the ground, so that the horizon is sampled densely. The sun disc is not in the table.
class SkyViewTable {
public:
    SkyViewTable(const Sky& sky, const glm::dvec3& camera, const glm::dvec3& sun, int width = 256,
                 int height = 256, const ExecContext& ctx = {});
    /// Radiance along unit direction `view` (bilinear in the table).
    Rgb radiance(const glm::dvec3& view) const;
    /// The same lookup in single precision (the per-pixel path of render_sky: the table
    /// holds floats, and float square roots and divisions are about twice as fast).
    void radiance(const float view[3], float out[3]) const;

private:
    void coords(const glm::dvec3& view, double& fx, double& fy) const;
    void direction(double fx, double fy, glm::dvec3& view) const;

    int m_width, m_height;
    double m_sin_horizon;       // sine of the geometric horizon elevation (<= 0)
    glm::dvec3 m_up, m_sun_h, m_side;  // zenith, horizontal towards the sun, and across
    float m_upf[3], m_sun_hf[3], m_sidef[3];  // the same in float
    std::vector<float> m_table;  // [row][column][rgb]
};

Status validate(const SkyRenderSettings& s);

/// Radiance seen from `camera` along `view`: the sky (and the sun disc when `sun_disk`), or,
/// for rays below the horizon, the Lambertian ground lit by sun and sky seen through the
/// atmosphere.
Rgb view_radiance(const Sky& sky, const glm::dvec3& camera, const glm::dvec3& view,
                  const glm::dvec3& sun, bool sun_disk = true, double sun_size_scale = 1.0);

/// Render linear Rec.709 radiance (absolute: luminance in cd/m^2) into `out` (3 channels).
/// Rays below the horizon see the ground (Lambertian, the atmosphere's albedo) through the
/// atmosphere. `table`, if given, is used instead of building one: it must have been made for
/// this camera altitude and sun (two renders of one sky at two sizes share it).
Status render_sky(ImageF& out, const Sky& sky, const SkyRenderSettings& settings,
                  const ExecContext& ctx = {}, const SkyViewTable* table = nullptr);

}  // namespace sunshift::atmosphere
