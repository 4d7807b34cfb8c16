// Internal: what a RelightPlan holds, and the per-pixel pieces shared by the plan and the
// frame (see relight.cpp for the method).
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include <glm/vec3.hpp>

#include <sunshift/core/camera.h>
#include <sunshift/render/relight.h>

namespace sunshift::render {

/// A colour field sampled every `step` pixels (node (i, j) at pixel (i step, j step)),
/// bilinear in between. Holds the colour transfer f of a 1/4-size render: f costs three logs
/// and three powers a pixel, and the renders are smooth (the sun disc is its own layer).
struct CoarseGrid {
    static constexpr int kStep = 4;
    int gw = 0, gh = 0;
    ImageF values;  ///< gw x gh x 3

    /// Bilinear value at frame pixel (x, y).
    void sample(int x, int y, float out[3]) const {
        const float fx = std::min(float(x) / kStep, float(gw - 1)), fy = std::min(float(y) / kStep, float(gh - 1));
        const int x0 = std::min(int(fx), std::max(0, gw - 2)), y0 = std::min(int(fy), std::max(0, gh - 2));
        const int x1 = std::min(x0 + 1, gw - 1), y1 = std::min(y0 + 1, gh - 1);
        const float tx = fx - float(x0), ty = fy - float(y0);
        const float* a = values.pixel(x0, y0);
        const float* b = values.pixel(x1, y0);
        const float* c = values.pixel(x0, y1);
        const float* d = values.pixel(x1, y1);
        for (int k = 0; k < 3; ++k) {
            const float top = a[k] + tx * (b[k] - a[k]);
            const float bot = c[k] + tx * (d[k] - c[k]);
            out[k] = top + ty * (bot - top);
        }
    }
};

/// The transfer f applied to a small (1/kSmallFactor) render, on the CoarseGrid of a
/// w x h frame.
CoarseGrid transfer_grid(const ImageF& small_render, const LabTransfer& f, int w, int h, const ExecContext& ctx);

/// A crop of a frame-sized single-channel map: its box and values (empty: nothing).
struct MapCrop {
    int x0 = 0, y0 = 0;
    ImageF values;
    bool contains(int x, int y) const {
        return !values.empty() && x >= x0 && y >= y0 && x < x0 + values.width() && y < y0 + values.height();
    }
};

/// The scene-dependent state of relight().
struct RelightPlan::Data {
    static constexpr int kSmallFactor = 4;  ///< the coarse renders are 1/4 size per axis

    const ImageF* photo = nullptr;
    const analysis::Scene* scene = nullptr;
    const atmosphere::Sky* sky = nullptr;
    // The settings the plan depends on (relight() refuses others).
    double altitude_m = 0, default_elevation_deg = 0, default_azimuth_deg = 0, sun_size = 1;

    int w = 0, h = 0;
    CameraSettings camera_settings;
    PinholeCamera camera{CameraSettings{}, 1, 1};
    glm::dvec3 camera_pos{0.0};
    double cos_disc = 1.0;         ///< cosine of the (scaled) sun disc radius
    double disc_radius_px = 1.0;   ///< the disc's radius on the image, pixels

    double el0 = 0, az0 = 0;  ///< original sun, camera-relative degrees
    glm::dvec3 sun0{0.0};
    double vis0 = 0;                       ///< visible fraction of the original sun disc
    glm::dvec3 irradiance0{0.0};           ///< sun x vis + sky irradiance on the ground
    double sun_power0 = 0;                 ///< vis x direct solar illuminance on the ground

    bool has_sky = false;
    double sky_weight = 0;                 ///< sum of the sky alpha
    std::array<double, 4> photo_sky{};     ///< alpha-weighted photo sky sum (r, g, b, sum a)
    double exposure = 1;                   ///< e: render units -> photo units
    ImageF cr0;                            ///< sky at the original sun, 1/4 size, x e
    ImageF alpha_small;                    ///< sky alpha, 1/4 size
    LabTransfer transfer;                  ///< f
    CoarseGrid f0;                         ///< f(cr0) on the frame's coarse grid
    std::vector<ImageF> alpha_pyramid;     ///< Gaussian pyramid of the sky alpha
    MapCrop sun_hole;                      ///< photo sun + glare weight (before the move factor)

    double log_photo = 0, log_samples = 0; ///< sum of log(1e-4 + L) of the photo, every 2nd pixel
};

/// Visible fraction of a sun disc towards `sun` (elevation `el_deg`): sky alpha x (1 - cloud)
/// averaged over the disc where it falls in the frame; outside the frame the sun counts as
/// unoccluded above the horizon. One rule for the original and the new sun, so an unmoved
/// sun changes nothing.
double disc_visibility(const RelightPlan::Data& p, const glm::dvec3& sun, double el_deg);

/// Light on a horizontal ground at the camera: direct sun x `vis` + sky irradiance (render
/// units), and the direct part's luminance.
glm::dvec3 ground_irradiance(const RelightPlan::Data& p, const glm::dvec3& sun, double vis);
double direct_illuminance(const RelightPlan::Data& p, const glm::dvec3& sun);

/// Camera-relative azimuth and elevation (degrees) of a world direction.
void az_el(const glm::dvec3& d, double& az_deg, double& el_deg);

}  // namespace sunshift::render
