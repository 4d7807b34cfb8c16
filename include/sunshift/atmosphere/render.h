// Rendering a sky image with no photograph: `sunshift sky`.
#pragma once

#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/camera.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>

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
};

Status validate(const SkyRenderSettings& s);

/// Radiance seen from `camera` along `view`: the sky (and the sun disc when `sun_disk`), or,
/// for rays below the horizon, the Lambertian ground lit by sun and sky seen through the
/// atmosphere.
Rgb view_radiance(const Sky& sky, const glm::dvec3& camera, const glm::dvec3& view,
                  const glm::dvec3& sun, bool sun_disk = true, double sun_size_scale = 1.0);

/// Render linear Rec.709 radiance (absolute: luminance in cd/m^2) into `out` (3 channels).
/// Rays below the horizon see the ground (Lambertian, the atmosphere's albedo) through the
/// atmosphere.
Status render_sky(ImageF& out, const Sky& sky, const SkyRenderSettings& settings,
                  const ExecContext& ctx = {});

}  // namespace sunshift::atmosphere
