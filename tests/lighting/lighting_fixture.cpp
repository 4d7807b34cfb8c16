#include "lighting/lighting_fixture.h"

#include <cmath>

#include <glm/vec3.hpp>

namespace sunshift::test {

void SyntheticScene::build() {
    camera.vfov_deg = 60.0;
    if (camera.pitch_deg == 0.0) camera.pitch_deg = -10.0;
    const PinholeCamera cam = pinhole();
    depth = ImageF(w, h, 1, 1e6f);
    alpha = ImageF(w, h, 1, 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = cam.direction(x + 0.5, y + 0.5);
            double t = INFINITY;
            if (d.z < 0.0) t = std::min(far_m, eye_m / -d.z);  // the ground
            if (wall && d.y > 0.0) {
                const double tw = wall_y / d.y;
                const glm::dvec3 p = d * tw;
                const bool in_notch = notch_half > 0.0 && std::fabs(p.x - notch_x) <= notch_half;
                if (tw < t && std::fabs(p.x) <= wall_half && p.z >= -eye_m && p.z <= wall_height - eye_m && !in_notch) t = tw;
            }
            if (std::isfinite(t)) {
                depth.at(x, y, 0) = float(t);
                alpha.at(x, y, 0) = 0.0f;
            }
        }
}

}  // namespace sunshift::test
