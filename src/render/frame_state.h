// Internal: the named buffers of one frame, shared by its passes (pass.h). Each field says
// which pass writes it; a pass reads only fields of passes before it in kPasses (relight.cpp)
// and the plan (plan/plan.h, per photo, immutable).
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/timer.h>
#include <sunshift/render/relight.h>

#include <sunshift/lighting/cloud_shadow.h>
#include <sunshift/lighting/shadow_map.h>

#include "imaging/pyramid.h"
#include "render/plan/plan.h"

namespace sunshift::render {

/// A layer of the frame made a row at a time by the pass that owns it and pulled by the pass
/// that consumes it (the blend), instead of being stored whole: the sky and foreground
/// layers are cheap per pixel and touched once, so a stored 1210 x 907 x 3 float layer would
/// cost its write and read back (about 2 x 13 MB of memory traffic a frame) for nothing.
/// With keep_aovs the consumer also copies each row into the layer's AOV.
class RowLayer {
public:
    virtual ~RowLayer() = default;
    /// The layer's AOV name.
    virtual const char* name() const = 0;
    /// Floats of scratch one row needs (a thread's own, reused row after row).
    virtual std::size_t scratch_floats() const = 0;
    /// Row y, pixels [x0, x1), into `out` indexed by x (3 floats a pixel, 3 w in all).
    virtual void row(int y, int x0, int x1, float* scratch, float* out) const = 0;
};

/// Tone-map statistics of one reduction tile (composite pass): a 1024-bin histogram of log10
/// luminance over [1e-4, 1e4] (1.8 % a bin) off the sun disc, and the log-average's sum.
struct ToneStats {
    static constexpr int kBins = 1024;
    std::array<std::uint32_t, kBins> hist{};
    double n = 0, log_sum = 0, samples = 0;
};

struct FrameState {
    FrameState(const RelightPlan::Data& plan_, const RelightSettings& settings_, const ExecContext& ctx_,
               Frame& frame_, FrameBuffers& buffers_, StageTimings* timings_)
        : plan(plan_), settings(settings_), ctx(ctx_), frame(frame_), buf(buffers_), timings(timings_),
          w(plan_.w), h(plan_.h) {}

    // Inputs of every pass.
    const RelightPlan::Data& plan;
    const RelightSettings& settings;
    const ExecContext& ctx;
    Frame& frame;             ///< outputs: image, hdr, metadata, aovs
    FrameBuffers& buf;        ///< reused memory (sky renders, pyramid, layers)
    StageTimings* timings;    ///< a pass may split its time into parts here (may be null)
    int w, h;                 ///< frame size (the plan's, at the plan's quality scale)
    int scale() const { return settings.quality.scale; }
    /// Publish a layer (only with keep_aovs; the name is the AOV file's).
    bool keep_aovs() const { return settings.keep_aovs; }
    void publish(const std::string& name, ImageF layer) const { frame.aovs[name] = std::move(layer); }

    // sun_placement: the new sun, camera-relative; how far it moved.
    double el1 = 0, az1 = 0;
    glm::dvec3 sun1{0.0};
    double angle_deg = 0;  ///< between the original and the new sun
    double t = 0;          ///< colour-transfer t (6.1)
    double moved = 0;      ///< 0 unmoved .. 1 from 1 degree on
    double vis1 = 0;       ///< visible fraction of the new disc
    double vis_ratio = 0;  ///< vis1 / vis0 in [0, 1] (1 for a sunless photo's visible sun)

    // sky_render: the sky for the new sun, photo units (buf.sky_half, buf.sky_small) and the
    // half-size render's bilinear taps onto the frame.
    std::optional<imaging::ExpandTaps> half_x, half_y;

    // transfer: f applied to the new render (f1) and, per coarse node, the ratio f1 / f0 and
    // (1 - t) f1 (rp, 6 channels).
    CoarseGrid f1, rp;
    LabTransfer transfer1;  ///< the f applied to the new render

    // clouds (passes/clouds.cpp): per frame pixel, where the photo's soft cloud mask is at
    // least kCloudMin (cloud_keep, cloud_paper) or the added clouds are (cloud_over):
    //   buf.cloud_colour (3 ch): keep, add: the volume's ratio new / original sun of the
    //     clouds and the sky behind them; paper: the transferred rendered cloud colour;
    //   buf.cloud_over (4 ch): add, procedural: rendered clouds (photo units, aerial
    //     perspective in) and their transmittance, composited over the sky layer;
    //   buf.cloud_depth (2 ch, every pixel): the transmittance of all clouds in front of the
    //     sky and their distance in metres (0: none), for shadows and light shafts.
    // cloud_fill: the photo's clouds are taken out (remove, procedural, paper): the sky
    // layer puts the plan's clear_fill under them.
    static constexpr float kCloudMin = 0.004f;
    /// The pixels keep marches: the photo's cloud, and the sun's own (the analysis clears the
    /// mask under the sun, whose glare hides the cloud there; the sky layer weighs them by the
    /// cloud cover around, which is pushed in over the sun).
    static bool keep_marches(float cloud, float sun) { return cloud >= kCloudMin || sun > 0.0f; }
    bool cloud_keep = false, cloud_paper = false, cloud_over = false, cloud_fill = false;
    double sun_transmittance = 1.0;  ///< of the clouds toward the new sun

    // shadows (passes/shadows.cpp): the shadow maps at the new sun (made for shadows or
    // shafts) and, with shadows, buf.visibility: the sun's visibility per frame pixel
    // (terrain x cloud transmittance, 1 channel).
    std::optional<lighting::ShadowMap> shadow1;
    std::optional<lighting::CloudShadowMap> cloud_shadow1;
    bool shadows = false;

    // sun_disc: the new disc (limb-darkened, behind clouds), photo units, on its box.
    MapCrop sun_disc;

    // sky_layer: C's row by row; the quarter-size maps' taps (shared with the foreground).
    std::unique_ptr<RowLayer> sky;
    std::optional<imaging::ExpandTaps> quarter_x, quarter_y;

    // shafts: buf.shaft (3 channels, frame pixels): the factor on the sky layer's rows,
    // in-scatter kept at the new sun / at the original (the sky RowLayer is wrapped).
    bool shafts = false;

    // aerial: in-scatter at the new sun (empty without aerial perspective).
    AerialGrid aerial1;

    // foreground: eq. 13's gain (replaced), Hunt's s, the edge fill's beta; C''f row by row.
    std::array<double, 3> gain{1.0, 1.0, 1.0};
    double hunt_s = 1.0;
    float beta = 0.0f;
    std::unique_ptr<RowLayer> foreground;

    // blend: frame.hdr (the blended, still compressed frame) and buf.layer_b.

    // composite: frame.hdr decompressed with the disc and the exposure; frame.image its
    // copy clamped at 0 for the tone map; the tone map's statistics.
    ToneStats tone_stats;
};

}  // namespace sunshift::render
