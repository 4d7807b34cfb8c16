// The relit photograph (paper sections 3, 6, 6.3): the photo's sky re-rendered for a new sun,
// colour transfer, foreground recolouring with the Hunt effect, Laplacian blending and
// photographic tone mapping.
//
// Frame assembly works in linear light in the photo's own (relative) units. A frame is an
// ordered list of passes (src/render/relight.cpp; frame_passes() describes them), each with
// its settings struct (settings.h), timed under its name and publishing its layers as AOVs;
// later effects (clouds, shadows, shafts, flare) are passes slotted into that list.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <sunshift/analysis/scene.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/clouds/volume.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/timer.h>
#include <sunshift/render/settings.h>

namespace sunshift::render {

/// The sun elevation (degrees) a sunless photo's sky suggests, from the sky's mean linear
/// Rec.709 colour: brightness and redness (sun_guess.cpp). In [-2, 35].
double guess_sun_elevation(const std::array<double, 3>& sky_mean);

/// Work buffers of relight(), kept in the Frame so that the next frame rendered into the
/// same Frame (a sequence, a strip, an editing session) reuses their memory instead of
/// faulting in fresh pages. Not part of the result.
struct FrameBuffers {
    ImageF sky_half, sky_small, layer_b, reduce_tmp, cloud_colour, cloud_over, cloud_depth, visibility, shaft;
    ImageF visibility_raw, visibility_tmp;  ///< the shadows pass's scratch
    std::vector<ImageF> pyramid, collapse;
    std::vector<float> shadow_storage;  ///< the shadow map's texels
};

/// One relit frame and its layers (all linear, photo-relative units).
struct Frame {
    ImageF image;    ///< final, tone mapped (linear, [0, 1]) unless tonemap none
    ImageF hdr;      ///< final before tone mapping
    std::map<std::string, ImageF> aovs;  ///< sky_render_original, sky_render, sky, foreground, sun, ...
    double transfer_t = 0.0;   ///< t of the colour transfer
    double hunt_s = 1.0;       ///< s of eq. 14
    double sun_elevation_deg = 0.0, sun_azimuth_deg = 0.0;  ///< new sun, camera-relative
    double sun_visible = 0.0;  ///< visible fraction of the new sun disc
    double key_scale = 1.0;    ///< k of the tone map
    double edge_fill = 0.0;    ///< beta: how much of the foreground fill replaced the photo under the sky edge
    double sun_transmittance = 1.0;  ///< of the clouds toward the new sun (1 without the volume)
    std::int64_t cloud_rays = 0, cloud_samples = 0;  ///< view rays marched, density samples taken
    std::int64_t shadow_triangles = 0;  ///< triangles rasterised into the new sun's shadow map
    double flare_weight = 0.0;          ///< the lens flare's overall weight (0: none drawn)
    double original_elevation_deg = 0.0, original_azimuth_deg = 0.0;  ///< the photo's sun
    std::string original_sun;  ///< where it comes from: photo | guessed | default
    FrameBuffers buffers;      ///< reused by the next relight() into this Frame
};

/// Reinhard et al. 2001 colour transfer in lαβ: f(c) = lab^-1((lab(c) - mu_src) * sd_tgt /
/// sd_src + mu_tgt) per axis.
struct LabTransfer {
    double src_mean[3] = {0, 0, 0}, src_std[3] = {1, 1, 1};
    double tgt_mean[3] = {0, 0, 0}, tgt_std[3] = {1, 1, 1};
    void apply(const float in[3], float out[3]) const;
    /// The same scaling of deviations for colours whose lαβ mean is `mean` instead of
    /// src_mean, with that change of mean passed through unscaled: g(c) = lab^-1((lab(c) -
    /// mean) sd_tgt / sd_src + mu_tgt + (mean - mu_src)). g = f when mean = src_mean.
    LabTransfer shifted(const double mean[3]) const;
};

/// Alpha-weighted mean RGB and the weight sum {r, g, b, sum w} (`alpha` empty: weight 1):
/// per-tile partials in double, combined in tile order (bit-identical for any threads).
std::array<double, 4> weighted_mean_rgb(const ImageF& rgb, const ImageF& alpha, const ExecContext& ctx);

/// Alpha-weighted lαβ mean and standard deviation of `rgb` (deterministic reduction), over
/// the pixels whose x and y are multiples of `step` (1: all of them).
void lab_statistics(const ImageF& rgb, const ImageF& alpha, const ExecContext& ctx, double mean[3],
                    double stdev[3], int step = 1);

/// The scene-dependent part of relight(), made once per photo by make_plan() and shared by
/// every frame of a sequence, a strip or an editing session: the camera, the original sun and
/// its visibility, the sky rendered at the original sun and the exposure that matches it to
/// the photo, the colour-transfer statistics and f on the transfer grid, the sky alpha's
/// Gaussian pyramid, the photo's sun hole and its tone-map statistics. Immutable and cheap
/// to copy. It keeps references: the photo, the scene and the sky must outlive it.
class RelightPlan {
public:
    struct Data;  // src/render/plan.h
    RelightPlan() = default;
    explicit RelightPlan(std::shared_ptr<const Data> data) : m_data(std::move(data)) {}
    bool empty() const { return !m_data; }
    const Data& data() const { return *m_data; }

private:
    std::shared_ptr<const Data> m_data;
};

/// What the clouds pass needs besides the settings (settings.clouds.mode other than off):
/// the noise textures as the marcher samples them (clouds::CloudNoise, from
/// clouds::get_noise: cached on disk) and, for mode add, the painted coverage (1 channel,
/// the photo's size, [0, 1]; empty: procedural coverage). Without resources, make_plan()
/// generates the noise itself (about 0.3 s on two cores).
struct CloudResources {
    std::shared_ptr<const clouds::CloudNoise> noise;
    ImageF mask;
};

/// Make the plan of `photo` (linear, as read) and its scene. Of the settings it uses the
/// sky altitude, the default sun (of a sunless photo) and its guess, the sun size, the
/// foreground normals, aerial perspective and the quality scale (at 2 or 4 the plan holds the
/// photo and the scene's maps box-downsampled by it, and every frame is that size).
/// Cancelled (ctx's token): Status::cancelled and `plan` untouched.
Status make_plan(const ImageF& photo, const analysis::Scene& scene, const atmosphere::Sky& sky,
                 const RelightSettings& settings, const ExecContext& ctx, RelightPlan& plan,
                 StageTimings* timings = nullptr, const CloudResources* clouds = nullptr);

/// Whether frames with `settings` can be made from `plan`: ok, or invalid_argument naming
/// what the plan depends on that differs (then make a new plan).
Status check_plan(const RelightPlan& plan, const RelightSettings& settings);

/// Relight the plan's photo for the new sun. invalid_argument if `settings` differ from the
/// plan's in what the plan depends on. With a cancel token in `ctx` (exec.h) it may return
/// Status::cancelled; the frame is then incomplete and must not be shown.
Status relight(const RelightPlan& plan, const RelightSettings& settings, const ExecContext& ctx,
               Frame& frame, StageTimings* timings = nullptr);

/// One pass of the frame as relight() runs it: its --timings name, the paper section it
/// implements, its inputs by how they vary (photo: made once by the plan; sun: remade when
/// the sun moves; settings: other frame settings), the buffers it writes and the layers it
/// publishes as AOVs.
struct PassDescription {
    std::string name, paper;
    std::vector<std::string> photo_inputs, sun_inputs, settings_inputs, outputs, layers;
};

/// The passes of a frame, in order.
std::vector<PassDescription> frame_passes();

/// make_plan() then relight(): one frame.
Status relight(const ImageF& photo, const analysis::Scene& scene, const atmosphere::Sky& sky,
               const RelightSettings& settings, const ExecContext& ctx, Frame& frame,
               StageTimings* timings = nullptr, const CloudResources* clouds = nullptr);

}  // namespace sunshift::render
