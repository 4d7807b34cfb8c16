// Pass sun_disc (paper 5.1): the new sun's disc, the atmosphere's transmitted solar radiance
// with limb darkening (Sky::sun_radiance) over the disc of the (scaled) solar radius, dimmed
// by the clouds in front of it (the volume's transmittance toward the sun; without the
// volume, the soft cloud mask), in photo units, on its bounding box. Not drawn when
// its centre is off the frame by more than its radius, nor with settings.sun.disc off; a disc
// narrower than a pixel goes into the pixel it lies in with its flux. The
// composite pass adds it after the blend (its radiance is 10^5-10^6 times the sky's).
//   reads  plan: camera, cos_disc, disc_radius_px, exposure; scene cloud_mask; sun1
//   writes sun_disc
//   layers sun
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/sky.h>

#include "render/frame_state.h"
#include "render/passes/passes.h"

namespace sunshift::render::passes {
namespace {

constexpr double kPi = 3.14159265358979323846;

// What the clouds let through at disc pixel (x, y): the volume's transmittance toward the
// sun (clouds pass), or without the volume 1 - the soft cloud mask there.
double clouds_in_front(const FrameState& f, const analysis::Scene& sc, int x, int y) {
    if (f.plan.clouds_mode != "off") return f.sun_transmittance;
    return 1.0 - (sc.cloud_mask.empty() ? 0.0 : sc.cloud_mask.at(x, y, 0));
}

// A disc narrower than a pixel (a half- or quarter-scale frame, a small --sun-size) covers no
// pixel centre. Its light goes into the pixel it lies in, keeping its flux: radiance x the
// disc's solid angle pi (a r)^2 over the pixel's solid angle (1 / f^2 at the centre of a
// pinhole of focal length f pixels), a the angular radius x the size scale. Otherwise a
// preview would lose its sun.
void splat_subpixel_disc(const FrameState& f, double px, double py, MapCrop& disc) {
    const RelightPlan::Data& p = f.plan;
    const int x = int(px), y = int(py);
    if (!disc.contains(x, y) || x < 0 || y < 0 || x >= f.w || y >= f.h) return;
    const double radius_rad = std::acos(std::clamp(p.cos_disc, -1.0, 1.0));
    const double focal_px = 0.5 * f.h / std::tan(0.5 * p.camera_settings.vfov_deg * kPi / 180.0);
    const double cover = std::min(1.0, kPi * radius_rad * radius_rad * focal_px * focal_px);
    const atmosphere::Rgb l = p.sky->sun_radiance(p.camera_pos, f.sun1, f.sun1, f.settings.sun.size);
    const analysis::Scene& sc = *p.scene;
    const double k = cover * p.exposure * clouds_in_front(f, sc, x, y);
    float* o = disc.values.pixel(x - disc.x0, y - disc.y0);
    o[0] = float(k * l.x);
    o[1] = float(k * l.y);
    o[2] = float(k * l.z);
}

class SunDiscPass final : public Pass {
public:
    const PassInfo& info() const override {
        static const PassInfo k{"Sun disc",
                                "5.1 (direct sunlight, tau L_d of eq. 6)",
                                {{"plan.camera", Varies::photo},
                                 {"scene.cloud_mask", Varies::photo},
                                 {"sun1", Varies::sun},
                                 {"sun_transmittance", Varies::sun},
                                 {"settings.sun.size", Varies::settings}},
                                {"sun_disc"},
                                {"sun"}};
        return k;
    }

    Status run(FrameState& f) const override {
        const RelightPlan::Data& p = f.plan;
        const analysis::Scene& sc = *p.scene;
        MapCrop& disc = f.sun_disc;
        double px = 0, py = 0;
        if (f.settings.sun.disc && p.camera.project(f.sun1, px, py)) {
            const double rad = p.disc_radius_px + 2.0;
            const int bx0 = std::max(0, int(px - rad)), bx1 = std::min(f.w, int(px + rad) + 1);
            const int by0 = std::max(0, int(py - rad)), by1 = std::min(f.h, int(py + rad) + 1);
            if (bx1 > bx0 && by1 > by0) {
                disc.x0 = bx0;
                disc.y0 = by0;
                disc.values = ImageF(bx1 - bx0, by1 - by0, 3, 0.0f);
                bool covered = false;
                for (int y = by0; y < by1; ++y)
                    for (int x = bx0; x < bx1; ++x) {
                        const glm::dvec3 v = p.camera.direction(x + 0.5, y + 0.5);
                        if (glm::dot(v, f.sun1) < p.cos_disc) continue;
                        const atmosphere::Rgb l = p.sky->sun_radiance(p.camera_pos, v, f.sun1, f.settings.sun.size);
                        const double k = p.exposure * clouds_in_front(f, sc, x, y);
                        float* o = disc.values.pixel(x - bx0, y - by0);
                        o[0] = float(k * l.x);
                        o[1] = float(k * l.y);
                        o[2] = float(k * l.z);
                        covered = true;
                    }
                if (!covered) splat_subpixel_disc(f, px, py, disc);
            }
        }
        if (f.keep_aovs()) {
            ImageF layer(f.w, f.h, 3, 0.0f);
            if (!disc.values.empty())
                for (int y = 0; y < disc.values.height(); ++y)
                    for (int x = 0; x < disc.values.width(); ++x)
                        for (int c = 0; c < 3; ++c) layer.at(disc.x0 + x, disc.y0 + y, c) = disc.values.at(x, y, c);
            f.publish("sun", std::move(layer));
        }
        return Status::ok();
    }
};

}  // namespace

const Pass& sun_disc() {
    static const SunDiscPass k;
    return k;
}

}  // namespace sunshift::render::passes
