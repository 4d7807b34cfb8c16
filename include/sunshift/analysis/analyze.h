// Photo analysis (paper section 4): sun, sky border and mask, horizon and camera, clouds,
// depth and colour statistics of one photograph. analyze() runs every step in order; the
// steps are public so tests (and tools) can run them alone.
//
// Order and why: the sky border (Shen & Wang sweep) comes first because the horizon is
// estimated from it; it is extended through cloud (sky_extend.cpp) and re-decided as one
// path over all columns (sky_path.cpp), the horizon following each; the horizon then bounds
// the sky refinement (no sky below the horizon, so a lake's reflection stays ground); the
// sun detector looks inside the sky; clouds are found among sky pixels; depth needs the
// horizon (ground-plane prior) and the masks (figure-10 refinement).
#pragma once

#include <string>
#include <vector>

#include <sunshift/analysis/scene.h>
#include <sunshift/analysis/settings.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/timer.h>
#include <sunshift/io/image_info.h>

namespace sunshift::analysis {

/// Display-encoded (sRGB) RGB in [0, 1] from linear Rec.709, through a 16-bit table: the
/// values the paper's thresholds are defined on. Values above 1 clip to 1.
ImageF display_encode(const ImageF& linear, const ExecContext& ctx);

// --- Sky border (paper 4.4) ------------------------------------------------------------

struct SkyBorder {
    std::vector<int> rows;  ///< b(x): sky is y < rows[x]; 0 = no sky in the column
    double threshold = 0.0; ///< chosen t
    double energy = 0.0;    ///< J_t at t
    bool found = false;     ///< false if no threshold split the image into sky and ground
    double texture_ratio = 0.0;  ///< mean gradient of the sky side over the ground side's
    bool reset_retried = false;  ///< the split came from a second sweep without the blue reset
    /// The best mirror axis's score when the texture test failed (-1: not measured); at
    /// least min_mirror_score kept the split (a reflecting lake or sea below a smooth sky).
    double mirror_score = -1.0;
    double extend_tau = 0.0;     ///< texture threshold of extend_sky_border (0 if not run)
    bool cloud_below = false;    ///< extend_sky_border took the region below the border for cloud
    bool silhouette_ground = false;  ///< ... or for a black cut-out (its darkness bounds the sky)
    std::int64_t extended_px = 0;  ///< pixels extend_sky_border added to the sky
    std::int64_t cut_px = 0;       ///< sky pixels below a shore line it removed
    int barrier_votes = 0;         ///< columns crossing that line (0: none found)
    /// That line per column (first row that cannot be sky); empty when none was found.
    std::vector<int> barrier;
    std::int64_t path_moved_px = 0;  ///< sum over columns of |row change| by refine_border_path
    std::int64_t haze_px = 0;        ///< rows trim_haze_band moved the border up by, summed
    std::int64_t land_px = 0;        ///< rows cut_land_band moved the border up by, summed
};

/// Shen & Wang's border sweep over t in [t_min, t_max] (one pass over the image: see
/// sky_border.cpp), then the median filter; swept again without the blue reset when the
/// first sweep finds no split. `display` is RGB in [0, 1].
SkyBorder find_sky_border(const ImageF& display, const SkySegmentSettings& settings,
                          const ExecContext& ctx);

/// Extend the border down through smooth cloud that stopped the sweep, never across a
/// straight shore or sea horizon (whose sky below is cut back to it) nor a trusted `horizon`
/// of the unextended border (horizon_trusted); sky_extend.cpp.
/// `max_roll_deg` bounds that line's slope.
SkyBorder extend_sky_border(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                            const SkySegmentSettings& settings, double max_roll_deg,
                            const ExecContext& ctx);

/// Distant land that the sweep's blue reset let into the sky joins the ground: a band of
/// cells textured like the ground and darker than the sky above them, spanning most of the
/// frame (land_band.cpp). Views rolled by more than 20 degrees (`horizon`) are left alone.
SkyBorder cut_land_band(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                        const SkySegmentSettings& settings, const ExecContext& ctx);

/// Re-decide the border for all columns at once: the path minimising a sky/ground
/// log-likelihood (colour and texture models learnt from `border`), an edge reward and a
/// truncated-L1 smoothness, by dynamic programming (sky_path.cpp). It may rise anywhere but
/// descend only to the deepest swept row nearby and never below `border.barrier`.
SkyBorder refine_border_path(const ImageF& display, const SkyBorder& border,
                             const SkySegmentSettings& settings, const ExecContext& ctx);

/// Move the border up over a band of hazy distant land above it (aerial perspective: a
/// ramp of colours mixing the sky's and the ground's that starts with one step at the true
/// skyline), where many neighbouring columns show one, within 8 % of the height of
/// `horizon` (haze_band.cpp).
SkyBorder trim_haze_band(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                         const SkySegmentSettings& settings, const ExecContext& ctx);

/// Whether the horizon estimated from `border` can be relied on: an override, or a line or
/// skyline below the top 5 % of a border holding at least 15 % of the image as sky (a
/// border stopped early by cloud gives a horizon as wrong as itself).
bool horizon_trusted(const SkyBorder& border, const Horizon& horizon, int height);

/// The energy J_t = 1 / (gamma |S_s| + |S_g| + gamma l1_s + l1_g) of two colour classes
/// given by their 3x3 covariance matrices (row-major). Exposed for tests.
double border_energy(const double sky_cov[9], const double ground_cov[9], double gamma);

// --- Horizon and camera (paper 4.1, 4.3) --------------------------------------------------

/// Horizon from the sky border (or the override in settings). See horizon.cpp for the
/// method.
Horizon estimate_horizon(const SkyBorder& border, int width, int height,
                         const HorizonSettings& settings);

/// The horizon through (x1, y1) and (x2, y2), with theta and rho filled.
Horizon horizon_from_points(double x1, double y1, double x2, double y2, int width, int height);

/// Roll and pitch of a pinhole camera of vertical fov `vfov_deg` whose rendered horizon
/// coincides with `h`: roll = theta, pitch = atan(rho / f) with f = (height/2) / tan(vfov/2).
CameraEstimate camera_from_horizon(const Horizon& h, int width, int height, double vfov_deg);

/// The vertical field of view: flag, else EXIF, else the default.
void choose_vfov(const CameraIntrinsicsSettings& settings, const io::ImageInfo& info,
                 CameraEstimate& camera);

// --- Sky mask ------------------------------------------------------------------------------

/// Binary sky mask from the border, refined by the sky colour model above the horizon
/// (settings.refine), and its soft alpha (guided filter). `display` RGB in [0, 1].
void build_sky_mask(const ImageF& display, const SkyBorder& border, const Horizon& horizon,
                    const SkySegmentSettings& settings, const ExecContext& ctx, ImageF& mask,
                    ImageF& alpha, SkyStats& stats);

// --- Sun ------------------------------------------------------------------------------------

/// Find the sun: flood fill from a click, or automatic detection inside `sky_mask` (may be
/// empty: whole image). Fills `obs` and the binary `sun_mask`. A click outside the image or
/// on a region darker than settings.min_seed_luminance is invalid_argument.
Status detect_sun(const ImageF& display, const ImageF& sky_mask, const SunSettings& settings,
                  const ExecContext& ctx, SunObservation& obs, ImageF& sun_mask);

/// The sun of a linear HDR photo by its radiance (sun_radiance.cpp), for automatic
/// detection: false (nothing decided, use detect_sun) when the sky holds no radiance above
/// settings.hdr_min_peak; otherwise fills `obs` (present or not) and `sun_mask`.
bool detect_sun_radiance(const ImageF& linear, const ImageF& sky_mask, const SunSettings& settings,
                         SunObservation& obs, ImageF& sun_mask);

/// The lens-flare ghosts of `sun` on the ground of `linear` (see flare_ghosts.cpp); none
/// without a clipped sun, or with the sun within 2 % of the diagonal from the image centre
/// (no axis).
std::vector<FlareGhost> detect_flare_ghosts(const ImageF& linear, const ImageF& sky_alpha, const SunObservation& sun,
                                            const SunSettings& settings, const ExecContext& ctx);

// --- Clouds (paper 4.5, 5.2.1) ---------------------------------------------------------

/// Minimum cross-entropy threshold (Li & Lee 1993) of a histogram: the bin index k
/// (threshold between bins k-1 and k) minimising the cross entropy between the values and
/// their two class means. Values of bin i are taken as `lo + (i + 0.5) * (hi - lo) / n`
/// shifted to be positive. Exposed for tests.
int mce_threshold_bin(const std::vector<double>& histogram);

/// HYTA: normalised B/R ratio on 8-bit display values, unimodal/MCE threshold, clouds are
/// sky pixels with lambda_N < tau. Fills the binary mask.
CloudStats detect_clouds(const ImageF& display, const ImageF& sky_mask,
                         const CloudSettings& settings, const ExecContext& ctx,
                         ImageF& cloud_binary);

/// Texture correction of HYTA's binary mask (beyond the paper; see cloud_texture.cpp):
/// clear sky pixels textured well above the clear sky's noise floor become cloud. Updates the
/// texture fields and cloud_fraction of `stats`.
void correct_clouds_by_texture(const ImageF& display, const ImageF& sky_mask,
                               const CloudSettings& settings, const ExecContext& ctx,
                               ImageF& cloud_binary, CloudStats& stats);

/// Shade correction (beyond the paper; see cloud_shade.cpp): the darker of two populations of
/// the clear sky's blue, far darker, no more saturated and sharply bounded, is cloud (shaded
/// bases, dark decks, dusk cumulus). Updates the shade fields and cloud_fraction of `stats`.
void correct_clouds_by_shade(const ImageF& display, const ImageF& sky_mask,
                             const CloudSettings& settings, const ExecContext& ctx,
                             ImageF& cloud_binary, CloudStats& stats);

/// The soft cloud mask of 5.2.1: M + (G * M - M) * noise, G a large Gaussian, noise a seeded
/// Perlin texture in [0, 1], limited to the sky alpha.
ImageF soft_cloud_mask(const ImageF& cloud_binary, const ImageF& sky_alpha,
                       const CloudSettings& settings, const ExecContext& ctx);

// --- Depth (paper 4.2, 5.3) --------------------------------------------------------------

/// Metric depth of every pixel (file, model or classical; sky and clouds filled in) and the
/// refined normalised map of figure 10. `linear` is the photo.
Status estimate_depth(const ImageF& linear, const ImageF& display, const Scene& scene,
                      const DepthSettings& settings, const ExecContext& ctx, ImageF& depth,
                      ImageF& refined, DepthInfo& info);

// --- Statistics (paper 6.1, 6.2) ---------------------------------------------------------

/// Mean linear colours of sky and foreground (weighted by the soft alpha), lαβ statistics
/// of the sky, visible-sun power; deterministic parallel reductions.
ColorStats color_statistics(const ImageF& linear, const ImageF& sky_alpha,
                            const ImageF& sun_mask, const ExecContext& ctx);

// --- Everything ---------------------------------------------------------------------------

/// Analyse `linear` (the photo read by io::read_image; `info` its header) into `scene`.
/// Stage times go to `timings` when not null.
Status analyze(const ImageF& linear, const io::ImageInfo& info, const AnalysisSettings& settings,
               const ExecContext& ctx, Scene& scene, StageTimings* timings = nullptr);

}  // namespace sunshift::analysis
