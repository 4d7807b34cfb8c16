// The relit photograph (paper sections 3, 6, 6.3): the photo's sky re-rendered for a new sun,
// colour transfer, foreground recolouring with the Hunt effect, Laplacian blending and
// photographic tone mapping.
//
// Frame assembly works in linear light in the photo's own (relative) units. Layers are kept
// as AOVs so later effects (clouds, shadows, shafts, flare) slot in between: see Frame.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <sunshift/analysis/scene.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/timer.h>

namespace sunshift::render {

/// Where the new sun goes.
enum class SunPlacement {
    original,   ///< where the photo's sun is (or the default sun of a sunless photo)
    pixel,      ///< --sun-to X,Y: through that image point (may lie outside the frame)
    angles,     ///< --sun-elevation / --sun-azimuth relative to the camera (azimuth 0 = view)
    delta,      ///< --sun-delta dEl,dAz from the original sun
};

struct RelightSettings {
    SunPlacement placement = SunPlacement::original;
    double sun_x = 0.0, sun_y = 0.0;            ///< pixel
    double elevation_deg = 0.0, azimuth_deg = 0.0;  ///< angles, or deltas
    /// Sun of a photo without one (its "original" position): behind the camera, high, so
    /// the visible sky is lit as on a clear afternoon...
    double default_elevation_deg = 45.0, default_azimuth_deg = 180.0;
    /// ... at the elevation guess_sun_elevation reads from the photo's sky, when it has one.
    bool guess_original_sun = true;
    double sun_size = 1.0;         ///< disc size scale
    double altitude_m = 10.0;      ///< camera above the ground
    bool transfer = true;          ///< colour transfer (6.1); off = rendered sky only
    /// t = 1 - exp(-(angle / transfer_scale_deg)^2): how far the sky moves from the photo's
    /// (t = 0) to the rendered one (t = 1) as the sun moves by `angle`.
    double transfer_scale_deg = 25.0;
    /// How f treats the new render's change of mean (lαβ) from the render at the original
    /// sun: "full" passes it through unscaled (the sky brightens and reddens as the
    /// atmosphere says), "scaled" applies f's per-channel std ratio to it as well (a
    /// uniform photo sky then hardly changes). See relight.cpp.
    std::string transfer_shift = "full";
    bool hunt = true;              ///< Hunt-effect desaturation (eq. 14)
    /// Light whose fall drives it: "total" (visible sun + sky on the foreground) or "sun"
    /// (the paper's visible sun power: a hidden sun gives a grey foreground). relight.cpp.
    std::string hunt_light = "total";
    /// Foreground gain: "irradiance" (sun + sky light on the ground, new / original, per
    /// channel) or "sky" (eq. 13's colour, irradiance luminance). See relight.cpp.
    std::string foreground_gain = "irradiance";
    /// Surfaces the foreground's light falls on: "hemisphere" (normals spread uniformly over
    /// the upper hemisphere: direct light x (1 + sin e) / 4, sky light x 3/4) or "up" (a
    /// horizontal ground: direct light x sin e). See plan.cpp.
    std::string foreground_normals = "hemisphere";
    bool sun_disk = true;
    /// reinhard (2002 global) | reinhard-local (2002 dodging and burning) | none
    std::string tonemap = "reinhard";
    /// How much the tone map re-exposes for the frame's brightness change, [0, 1] (0 keeps
    /// absolute changes, 1 normalises the log-average as Reinhard 2002 does).
    double adaptation = 0.5;
    double exposure_ev = 0.0;
    /// Aerial perspective on the foreground from the scene's depth: the haze between the
    /// camera and each point (the atmosphere's in-scattering, camera to point) is taken out
    /// for the original sun and put back for the new one. Off by default (see relight.cpp).
    bool aerial_perspective = false;
    bool keep_aovs = false;  ///< fill Frame::aovs (copies of every layer)
};

/// The sun elevation (degrees) a sunless photo's sky suggests, from the sky's mean linear
/// Rec.709 colour: brightness and redness (sun_guess.cpp). In [-2, 35].
double guess_sun_elevation(const std::array<double, 3>& sky_mean);

/// Range checks; invalid_argument names the field.
Status validate(const RelightSettings& settings);

/// Work buffers of relight(), kept in the Frame so that the next frame rendered into the
/// same Frame (a sequence, a strip, an editing session) reuses their memory instead of
/// faulting in fresh pages. Not part of the result.
struct FrameBuffers {
    ImageF sky_half, sky_small, layer_b, reduce_tmp;
    std::vector<ImageF> pyramid, collapse;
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

/// Burt & Adelson Laplacian-pyramid blend: out = a * mask + b * (1 - mask) band by band,
/// the mask's Gaussian pyramid weighting each band. Levels from the size (coarsest >= 8 px).
ImageF laplacian_blend(const ImageF& a, const ImageF& b, const ImageF& mask, const ExecContext& ctx);

/// Fill the pixels marked by `hole` (1 = unknown, fractional = partly) smoothly from their
/// surroundings by push-pull (Gortler et al. 1996); known pixels keep their values.
ImageF push_pull_fill(const ImageF& rgb, const ImageF& hole, const ExecContext& ctx);

/// Reinhard et al. 2002 global photographic operator with key scale `k` (scene luminance is
/// multiplied by k) and white point `white`: Ld = L (1 + L / white^2) / (1 + L), colour
/// ratios kept. white = 1 is the identity on [0, 1].
void tonemap_reinhard(ImageF& rgb, double k, double white, const ExecContext& ctx);

/// Reinhard et al. 2002 local operator (dodging and burning): per pixel the largest of 8
/// centre-surround scales over which the luminance is still uniform, Ld = L (1 + V1 / white^2)
/// / (1 + V1) with V1 the local average there (V1 = L gives the global operator).
void tonemap_reinhard_local(ImageF& rgb, double k, double white, const ExecContext& ctx);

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

/// Make the plan of `photo` (linear, as read) and its scene. Of the settings it uses the
/// altitude, the default sun (of a sunless photo), the sun size and aerial_perspective.
Status make_plan(const ImageF& photo, const analysis::Scene& scene, const atmosphere::Sky& sky,
                 const RelightSettings& settings, const ExecContext& ctx, RelightPlan& plan,
                 StageTimings* timings = nullptr);

/// Relight the plan's photo for the new sun. invalid_argument if `settings` differ from the
/// plan's in what the plan depends on.
Status relight(const RelightPlan& plan, const RelightSettings& settings, const ExecContext& ctx,
               Frame& frame, StageTimings* timings = nullptr);

/// make_plan() then relight(): one frame.
Status relight(const ImageF& photo, const analysis::Scene& scene, const atmosphere::Sky& sky,
               const RelightSettings& settings, const ExecContext& ctx, Frame& frame,
               StageTimings* timings = nullptr);

}  // namespace sunshift::render
