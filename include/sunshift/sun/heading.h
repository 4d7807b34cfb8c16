// The camera's compass heading from the photo's own sun ("this photo at 20:45" needs to know
// where north is): the photo's sun seen at camera-relative azimuth a_cam (its pixel through
// the scene's camera: roll, pitch, field of view), SPA's sun at the capture time and place at
// compass azimuth a_spa (from north, eastward), so the view direction points at
//     heading = a_spa - a_cam   (mod 360).
// The capture time is EXIF DateTimeOriginal, which holds no zone: its UTC offset comes from
// EXIF OffsetTimeOriginal when the camera wrote it, else from the user (--capture-tz).
#pragma once

#include <string>

#include <sunshift/analysis/scene.h>
#include <sunshift/core/status.h>
#include <sunshift/sun/spa.h>

namespace sunshift::sun {

/// Camera-relative azimuth and elevation (degrees; azimuth 0 = the view direction, positive to
/// the right, as render's --sun-azimuth) of image point (x, y) of `scene`'s camera.
void camera_angles_of_pixel(const analysis::Scene& scene, double x, double y, double& azimuth_deg,
                            double& elevation_deg);

/// EXIF "YYYY:MM:DD HH:MM:SS" with a UTC offset "+HH:MM" (OffsetTimeOriginal's form).
Status parse_exif_time(const std::string& datetime, const std::string& utc_offset, CivilTime& out);

/// The heading (compass azimuth of the view direction, [0, 360)) that puts SPA's sun at
/// `capture` and `place` where the scene's sun is. bad_input when the scene has no sun.
/// `at_capture` (if not null) receives SPA's position.
Status calibrate_heading(const analysis::Scene& scene, const CivilTime& capture, const Observer& place,
                         double& heading_deg, SolarPosition* at_capture = nullptr);

}  // namespace sunshift::sun
