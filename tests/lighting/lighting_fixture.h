// A synthetic scene for the lighting tests: flat ground 2 m below a level camera and a wall of
// known size in front of it, as a metric depth map (the distance along each view ray) and a
// sky alpha, so that shadows, shafts and their lengths have closed forms.
#pragma once

#include <sunshift/core/camera.h>
#include <sunshift/core/image.h>

namespace sunshift::test {

struct SyntheticScene {
    int w = 480, h = 360;
    CameraSettings camera;     ///< vfov 60, pitch -10 (the wall whole in view), yaw 0 (+y)
    double eye_m = 2.0;        ///< camera above the ground
    double wall_y = 25.0;      ///< the wall's plane y = wall_y (metres ahead)
    double wall_half = 10.0;   ///< |x| <= wall_half
    double wall_height = 10.0; ///< above the ground
    /// A notch in the wall's top (a gap of the wall's full height) over |x - notch_x| <= notch_half; 0: none.
    double notch_x = 0.0, notch_half = 0.0;
    double far_m = 300.0;      ///< the ground ends here (depth cap)
    bool wall = true;
    ImageF depth, alpha;       ///< made by build()
    void build();
    PinholeCamera pinhole() const { return PinholeCamera(camera, w, h); }
};

}  // namespace sunshift::test
