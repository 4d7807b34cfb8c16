// The editing session behind `sunshift edit` (paper sections 3 and 8: click the sun once, then
// drag it and see the photo relit at once), usable without any window: the editor is a thin
// layer over it, and tests drive it directly.
//
// A session holds one analysed photo, the atmosphere, the cloud noise and one relight plan per
// frame scale (1 full, 2 half, 4 quarter, 8 eighth; the preview is the scale that makes about
// 80 000 pixels: 4 for 1210 x 907, 8 for 2400 x 1600). The plans hold all per-photo work
// (downsampled photo and maps, statistics, the original sky, pyramids, the original sun's
// shadows); a frame with a new sun reuses them and recomputes only what depends on the sun. A
// plan is remade only when a setting it depends on changes (render::check_plan: sun size,
// cloud mode, shadows, shafts, the cloud layer); counters() tells how often that happened.
//
// Every setting the session exposes is a flag of `sunshift render`: render_arguments() writes
// the command line that reproduces a frame bit for bit from the session's scene bundle.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <sunshift/analysis/scene.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/status.h>
#include <sunshift/core/timer.h>
#include <sunshift/render/relight.h>

namespace sunshift::edit {

/// What an editing session changes; each field is one `sunshift render` flag, everything
/// else stays at render's defaults.
struct EditSettings {
    /// The new sun through photo pixel (sun_x, sun_y) (--sun-to); false: the photo's own
    /// sun (no flag). Positions are kept to 1/100 px (set_sun) so that the printed flag
    /// parses back to the same number.
    bool sun_moved = false;
    double sun_x = 0.0, sun_y = 0.0;
    std::string clouds = "keep";  ///< --clouds: keep, paper, remove, add, procedural, off
    double coverage = 0.5;        ///< --coverage, [0, 1]
    double cloud_type = 0.75;     ///< --cloud-type: 0 stratus, 0.5 stratocumulus, 1 cumulus
    double sun_size = 1.0;        ///< --sun-size, (0, 50]
    double exposure_ev = 0.0;     ///< --exposure, stops, [-30, 30]
    bool shadows = false, shafts = false, flare = false;  ///< --shadows --shafts --flare
    bool transfer = true;                                 ///< false: --no-transfer

    /// Move the sun to photo pixel (x, y), rounded to 1/100 px.
    void set_sun(double x, double y);
};

/// The cloud modes in the order the editor cycles through them.
const std::vector<std::string>& cloud_modes();

/// The relight settings of `e` at frame scale `scale` (1, 2 or 4): render's defaults plus the
/// fields above, exactly as `sunshift render` builds them from render_arguments(e).
render::RelightSettings relight_settings(const EditSettings& e, int scale = 1);

/// The `sunshift render` flags for `e` (after the input and -o), one argument each, unquoted.
std::vector<std::string> render_arguments(const EditSettings& e);

/// A whole shell command line, each argument single-quoted where it needs it.
std::string shell_command(const std::vector<std::string>& argv);

/// How much per-photo work the session did: the counters an interactive session must keep
/// still while the sun is dragged.
struct SessionCounters {
    std::int64_t plans = 0;   ///< make_plan calls (per-photo work: maps, statistics, tables)
    std::int64_t frames = 0;  ///< relight calls that completed
    std::int64_t cancelled = 0;  ///< frames or plans stopped by a cancel token
};

class Session {
public:
    /// Take the photo (linear, as io::read_image gives it), its scene (of the same size), the
    /// atmosphere (kept by reference: `luts` must outlive the session) and the cloud resources
    /// (noise: needed for every cloud mode but off).
    /// The photo and alpha at scales 2 and 4 (photo_at) are made here, with `ctx`.
    Session(ImageF photo, analysis::Scene scene, const atmosphere::AtmosphereLuts& luts,
            render::CloudResources clouds, const ExecContext& ctx);
    // The plans keep references to the photo and the scene: the session stays where it is.
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    const ImageF& photo() const { return m_photo; }
    const analysis::Scene& scene() const { return m_scene; }
    int width() const { return m_photo.width(); }
    int height() const { return m_photo.height(); }

    /// The preview's scale: the least of 1, 2, 4, 8 whose frame has at most 80 000 pixels
    /// (1210 x 907: 4, a 302 x 227 frame, the size the preview benchmarks time).
    int preview_scale() const;

    /// Render `e` at `scale` (1, 2, 4, 8) into `frame`, making that scale's plan first if it has
    /// none or its plan does not fit `e`. With a cancel token in `ctx`: Status::cancelled
    /// when stopped (the frame is then incomplete; the plans kept are whole).
    Status render(const EditSettings& e, int scale, const ExecContext& ctx, render::Frame& frame,
                  StageTimings* timings = nullptr);

    /// The photo box-downsampled by `scale` (1, 2, 4, 8) as the plan of that scale holds it (the
    /// guide of the preview's upsample).
    const ImageF& photo_at(int scale) const;
    /// The sky alpha likewise.
    const ImageF& alpha_at(int scale) const;

    SessionCounters counters() const { return m_counters; }

private:
    struct Level {
        render::RelightPlan plan;
        ImageF photo, alpha;
    };
    Level& level(int scale);
    const Level& level(int scale) const;

    ImageF m_photo;
    analysis::Scene m_scene;
    std::shared_ptr<const atmosphere::Sky> m_sky;
    render::CloudResources m_clouds;
    Level m_levels[4];  // scale 1, 2, 4, 8
    SessionCounters m_counters;
};

/// Upsample a reduced frame to the display (the preview's depth- and mask-aware upsample).
/// `frame` is the frame at its scale, `frame_photo` and `frame_alpha` the photo and sky alpha
/// at that scale (Session::photo_at / alpha_at), `photo` and `alpha` those at the display
/// size (any size). The sky side is the frame's colour, bilinear with weights alpha; the
/// foreground side is the frame's change of the photo, (f + e) / (p + e) with e = 1/64,
/// bilinear with weights 1 - alpha, times the display's own photo: the foreground keeps its
/// full-resolution texture and neither side bleeds across the skyline. The two are mixed by
/// the display's alpha. A neighbourhood with no weight on one side takes the plain bilinear.
void upsample_frame(const ImageF& frame, const ImageF& frame_photo, const ImageF& frame_alpha,
                    const ImageF& photo, const ImageF& alpha, const ExecContext& ctx, ImageF& out);

/// The same, written as the display's 8-bit sRGB B, G, R bytes (the editor's path: no float
/// frame at the display size is stored).
void upsample_frame_bgr8(const ImageF& frame, const ImageF& frame_photo, const ImageF& frame_alpha,
                         const ImageF& photo, const ImageF& alpha, const ExecContext& ctx,
                         std::vector<std::uint8_t>& out);

/// Area-resample an image (any channels) to width x height (OpenCV INTER_AREA; the display's
/// copy of the photo, its alpha and full-resolution frames).
ImageF resize_area(const ImageF& src, int width, int height);

}  // namespace sunshift::edit
