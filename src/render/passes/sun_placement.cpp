// Pass sun_placement: where the new sun is (paper 3: the user drags the sun; here the
// placement flags), how far it moved from the photo's, and how much of its disc is visible.
//   reads  plan: the original sun (el0, az0, sun0, vis0), the camera; settings.sun
//   writes el1, az1, sun1 (camera-relative degrees, unit vector), angle_deg, moved, vis1,
//          vis_ratio; the frame's sun metadata
#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class SunPlacementPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Sun placement",
                                "3 (the user moves the sun)",
                                {{"plan.sun0", Varies::photo}, {"settings.sun", Varies::sun}},
                                {"el1", "az1", "sun1", "angle_deg", "moved", "vis1", "vis_ratio"},
                                {}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        const SunSettings& s = f.settings.sun;
        double el1 = p.el0, az1 = p.az0;
        switch (s.placement) {
            case SunPlacement::original: break;
            case SunPlacement::pixel: {
                // Photo pixels; the plan's camera is at its quality scale.
                const double k = 1.0 / f.scale();
                az_el(p.camera.direction(s.x_px * k, s.y_px * k), az1, el1);
                break;
            }
            case SunPlacement::angles:
                el1 = s.elevation_deg;
                az1 = s.azimuth_deg;
                break;
            case SunPlacement::delta:
                el1 = std::clamp(p.el0 + s.elevation_deg, -90.0, 90.0);
                az1 = p.az0 + s.azimuth_deg;
                break;
        }
        f.el1 = el1;
        f.az1 = az1;
        // The original sun is the plan's own direction, not its round trip through azimuth
        // and elevation (which is off by ~1e-8 and so "moves" the sun by 1e-6 degrees).
        f.sun1 = s.placement == SunPlacement::original ? p.sun0 : direction_from_az_el(az1, el1);
        // atan2(|a x b|, a . b): exact near 0 where acos(a . b) loses half the digits.
        f.angle_deg = std::atan2(glm::length(glm::cross(p.sun0, f.sun1)), glm::dot(p.sun0, f.sun1)) / kDeg;
        // The photo's own sun, glare and halo leave only once the sun has really moved:
        // m = 0 unmoved .. 1 from 1 degree on (an unmoved sun gives the photo back).
        f.moved = std::clamp(f.angle_deg / 1.0, 0.0, 1.0);
        // The same visibility rule for both suns (disc_visibility), so an unmoved one
        // changes nothing; a sunless photo's visible sun counts as fully visible.
        f.vis1 = f.angle_deg < 1e-9 ? p.vis0 : disc_visibility(p, f.sun1, el1);
        f.vis_ratio = p.vis0 > 0 ? std::clamp(f.vis1 / p.vis0, 0.0, 1.0) : (f.vis1 > 0 ? 1.0 : 0.0);

        Frame& fr = f.frame;
        fr.sun_elevation_deg = el1;
        fr.sun_azimuth_deg = az1;
        fr.original_elevation_deg = p.el0;
        fr.original_azimuth_deg = p.az0;
        fr.original_sun = p.original_sun;
        fr.sun_visible = f.vis1;
        return Status::ok();
    }
};

}  // namespace

const Pass& sun_placement() {
    static const SunPlacementPass k;
    return k;
}

}  // namespace sunshift::render::passes
