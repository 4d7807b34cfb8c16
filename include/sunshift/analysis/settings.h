// Settings of the analysis stage (paper section 4, 5.2.1 and 5.3): one struct per step,
// gathered in AnalysisSettings and passed down by const reference.
//
// Thresholds that the paper defines on 8-bit display values (the sky border's gradient
// threshold t, the blue reset threshold) keep those units here, so the flags read as in the
// paper; internally every step works on display-encoded floats in [0, 1].
#pragma once

#include <optional>
#include <string>

#include <sunshift/core/status.h>

namespace sunshift::analysis {

/// How the sun is found.
enum class SunMode {
    automatic,  ///< detect a compact near-saturated blob in the sky (default)
    click,      ///< flood-fill from a user click (SunSettings::click_x/y)
    none,       ///< the photo has no visible sun (--no-sun)
};

struct SunSettings {
    SunMode mode = SunMode::automatic;
    double click_x = 0.0;  ///< click, pixels of the upright image (mode click)
    double click_y = 0.0;
    /// A click searches this far (fraction of the image diagonal) for the brightest pixel,
    /// so a click a little off the disc still finds it. (0, 0.5]
    double search_radius = 0.03;
    /// Flood fill keeps connected pixels whose display luminance is at least this fraction
    /// of the seed's: "near the clicked brightness". Low enough for JPEG ringing and the
    /// soft limb of a clipped sun. (0, 1)
    double fill_fraction = 0.96;
    /// The seed must be at least this bright (display luminance, [0, 1]) to be a sun; a click
    /// on a darker region is an error.
    double min_seed_luminance = 0.75;
    /// A display sample at or above this is clipped (8-bit 254.5/255).
    double clip_level = 254.5 / 255.0;
    /// Automatic detection reports a sun only above this confidence. [0, 1]
    double min_confidence = 0.5;
    /// ... and only when the sky's luminance falls off around it (the glow test of
    /// sun.cpp: a glint on a wall, wet sand or a cloud top has no glare). [-1, 1]
    double min_falloff = 0.1;
    /// Least glow smoothness of an automatic candidate (sun.cpp), when it can be tested.
    double min_smoothness = 0.15;
    /// The aureole test (sun.cpp): the sky's luminance must fall by this much from the ring
    /// at 1.5 R to the ring at 4 R around the located sun, and its warmth (R - B) / (R + B)
    /// by this much; or the fill must hold a white core (all channels clipped) of at least
    /// min_white_core of its pixels without touching the frame.
    double min_aureole_drop = 0.10;
    double min_aureole_warming = 0.01;
    double min_white_core = 0.2;
    /// HDR photos (sun_radiance.cpp): a sky with radiance above this (linear; display white
    /// is 1) is decided by radiance; the sun is there when its peak reaches hdr_min_ratio
    /// times the sky's median, and its mask holds the connected pixels at hdr_fill_fraction
    /// of the peak or more.
    double hdr_min_peak = 1.5;
    double hdr_min_ratio = 200.0;
    double hdr_fill_fraction = 0.01;
    /// Look for the sun's lens-flare ghosts on the ground (flare_ghosts.cpp).
    bool ghosts = true;
    /// A ghost's light must stand this far above its surroundings' texture (flare_ghosts.cpp).
    double min_ghost_score = 2.0;
};

/// Horizon line and camera orientation (paper 4.1, 4.3).
struct HorizonSettings {
    /// Override: the horizon through two image points (pixels).
    std::optional<double> x1, y1, x2, y2;
    /// Override: the horizon's angle (degrees, positive when it descends to the right) and
    /// the height where it crosses the image's centre column (pixels from the top).
    std::optional<double> angle_deg, height_px;
    /// A straight horizon is accepted when this fraction of the sky border's columns lie
    /// within `line_tolerance` of one line, counting the columns where the line is inside the
    /// image (a steeply rolled horizon leaves through the top or bottom), and at least 35 %
    /// of the width in any case. (0, 1]
    double min_line_support = 0.6;
    /// Inlier distance of the line fit, as a fraction of the image height. (0, 0.2]
    double line_tolerance = 0.006;
    /// Largest |roll| (degrees) the line fit may return; steeper lines are skylines. 60: a
    /// banking UAV; 35 (before) missed the 43-48 degree frames of the UAV ground truth.
    double max_roll_deg = 60.0;
    /// Second line test, for a plain's edge a few kilometres off (a bumpy field or hedge line
    /// seen by a slightly rolled camera): twice the tolerance, but it must hold this fraction
    /// of the line's in-image columns. Any roll. The shared landscape skylines reach at most
    /// 0.67 at this tolerance, the rolled UAV plains 0.85-0.92.
    double medium_line_tolerance = 0.0125;
    double medium_line_support = 0.8;
    /// Third, looser line test (a bumpy tree line or field edge seen rolled): tolerance as
    /// a fraction of the height, and the fraction of the line's in-image columns it must hold.
    double loose_line_tolerance = 0.025;
    double loose_line_support = 0.8;
    double loose_line_min_roll_deg = 8.0;  ///< ... and the least roll it may return
};

/// Camera intrinsics.
struct CameraIntrinsicsSettings {
    /// Vertical field of view override (degrees); otherwise EXIF, otherwise `default_vfov_deg`.
    std::optional<double> vfov_deg;
    double default_vfov_deg = 80.0;  ///< the paper's fixed value
};

/// Sky segmentation (paper 4.4; Shen & Wang 2013 with the paper's two changes).
struct SkySegmentSettings {
    double t_min = 5.0;     ///< first gradient threshold (Sobel magnitude, 8-bit units)
    double t_max = 600.0;   ///< last threshold
    double t_step = 5.0;    ///< threshold step
    double gamma = 2.0;     ///< weight of the sky terms in J_t
    /// Gradients are reset to 0 where the blue channel exceeds this (8-bit display value),
    /// so cloud edges do not stop the border; > 255 disables the reset.
    double blue_reset = 128.0;
    int median_size = 3;    ///< median filter of the border, columns (odd, 1 = off)
    /// Beyond the paper: the chosen sky side must be smoother than the ground side (mean
    /// gradient ratio at most this), else the photo is taken to have no sky.
    double max_texture_ratio = 0.6;
    /// ... unless the photo holds a reflection: a mirror axis whose score (sky_border.cpp
    /// mirror_score, the correlation of the rows above it, flipped, with those below) is at
    /// least this. A calm lake under fog is as smooth as the fog (texture ratio 1.02 on the
    /// shared fog dusk lake, 0.86 mirror; the shared sky-only photos 0.28-0.51).
    double min_mirror_score = 0.7;
    /// Beyond the paper: reclassify pixels by colour against the sky's colour model (a
    /// Gaussian in RGB fitted to the pixels above the border): branches/wires above the
    /// border become ground, sky seen through gaps below it (and above the horizon) becomes
    /// sky.
    bool refine = true;
    /// Mahalanobis distance (in sigmas) beyond which a pixel above the border is not sky.
    double not_sky_sigma = 6.0;
    /// Mahalanobis distance within which a pixel below the border is sky.
    double is_sky_sigma = 2.0;
    /// Beyond the paper: extend the border down through smooth, non-vegetation cells (grey,
    /// dark or coloured cloud that stops the sweep at its first edge; sky_extend.cpp).
    bool extend = true;
    /// Texture threshold between the sky's and the ground's median cell texture (0 = the
    /// sky's, 1 = the ground's).
    double extend_texture = 0.25;
    /// Longest run of textured cells a column's walk crosses (a cloud edge), fraction of
    /// the image height.
    double extend_gap = 0.02;
    /// Fraction of the columns whose walks must cross one straight line for it to be a
    /// shore or sea horizon (a barrier to the extension).
    double barrier_support = 0.4;
    /// Beyond the paper: re-decide the border as one optimal path over all columns
    /// (sky_path.cpp): colour + texture log-likelihood, edge reward, smoothness.
    bool path = true;
    double path_lambda = 0.5;  ///< cost per row of step between neighbouring columns (llr units)
    double path_tau = 0.05;    ///< largest step cost, as a fraction of the height in rows x 1 llr
    double path_edge = 3.0;    ///< reward for lying on a vertical grey edge (llr units)
    double path_rise = 2.0;    ///< cost per row of rising above the swept border (llr units)
    /// Beyond the paper: a band of hazy distant land right above the border (colours on a
    /// ramp from the sky's to the ground's) joins the ground (haze_band.cpp).
    bool haze = true;
    /// A band of distant land inside the sky (textured like the ground, darker than the sky
    /// above it, across most of the frame) joins the ground (land_band.cpp).
    bool land_band = true;
    /// Soft alpha edge: guided filter (He et al. 2010) of the binary mask with the photo's
    /// luminance as guide; radius in pixels at 1000 px image height (scaled with the image).
    double alpha_radius = 6.0;
    double alpha_epsilon = 1e-3;  ///< guided filter regulariser (display units squared)
};

/// Cloud detection (paper 4.5; HYTA, Li et al. 2011) and the soft mask of 5.2.1.
struct CloudSettings {
    /// Fixed threshold on the normalised B/R ratio (overrides the HYTA choice).
    std::optional<double> threshold;
    double unimodal_std = 0.03;     ///< T_s: std(lambda_N) at or below this -> unimodal
    double unimodal_tau = 0.250;    ///< tau for unimodal histograms
    /// Beyond HYTA: an MCE split whose cloud class is blue on average (mean lambda_N above
    /// unimodal_tau) in a narrow histogram (std at most this) is two shades of one blue sky,
    /// and the histogram is taken as unimodal (clouds.cpp). The shared fog dusk lake: std
    /// 0.073, class mean 0.37; a blue sky with thin cirrus (the kite photo) 0.26, 0.30.
    double blue_split_std = 0.10;
    /// A sky whose lambda_N a quadratic surface explains this well (variance share) is one
    /// smooth gradient (twilight): only what lies well below the surface is cloud (clouds.cpp).
    double smooth_sky_r2 = 0.97;
    int histogram_bins = 256;       ///< bins of lambda_N over [-1, 1] for MCE
    /// Soft mask: Gaussian sigma as a fraction of the image diagonal ("a large Gaussian").
    double blur_sigma = 0.01;
    /// Perlin noise feature size, fraction of the image diagonal.
    double noise_scale = 0.02;
    int noise_octaves = 3;
    /// Texture correction of HYTA (cloud_texture.cpp): textured "clear" sky is cloud.
    /// --no-cloud-texture turns it off.
    bool texture = true;
    /// A clear pixel is cloud when its texture exceeds this multiple of the clear sky's
    /// texture floor (and the floor + 1.5 8-bit levels). > 1
    double texture_factor = 3.0;
    /// Shade correction (cloud_shade.cpp): the clear sky's darker blue class is cloud when
    /// its mean blue is at most shade_ratio of the brighter class's and their boundary is at
    /// least shade_edge sharp (ln B per frame height). --no-cloud-shade turns it off.
    bool shade = true;
    double shade_ratio = 0.4;   ///< in (0, 1)
    double shade_edge = 4.0;    ///< > 0
};

/// Where the depth comes from (paper 4.2; our classical default needs no model).
enum class DepthSource { classical, file, model };
/// What a user depth file holds.
enum class DepthKind {
    metric,    ///< metres
    inverse,   ///< 1 / distance (e.g. disparity-like network output), larger = nearer
    relative,  ///< any increasing function of distance, rescaled to the scene's range
};

struct DepthSettings {
    DepthSource source = DepthSource::classical;
    std::string file;        ///< --depth FILE
    DepthKind kind = DepthKind::metric;
    std::string model;       ///< --depth-model FILE (ONNX, through OpenCV dnn)
    int model_input = 256;   ///< square input size of the model (pixels)
    double camera_height_m = 2.0;  ///< ground-plane prior: eye height above the ground
    double max_distance_m = 20000.0;  ///< farthest foreground (the horizon's distance cap)
    /// Haze cue (dark channel prior, He et al. 2009): patch radius in pixels at 1000 px
    /// height, and the extinction coefficient turning -ln(transmission) into metres.
    double haze_patch = 7.0;
    double haze_beta_per_m = 1.0 / 8000.0;
    double smooth_radius = 8.0;  ///< edge-aware smoothing radius at 1000 px height
    /// Refined depth (paper figure 10), normalised: foreground in [0, f_end], clouds in
    /// [c_start, c_end], sky at 1 - (sky below sun), the sun at 1.
    double f_end = 0.6;
    double c_start = 0.7;
    double c_end = 0.85;
    double sky_value = 0.95;
    double cloud_distance_m = 3000.0;  ///< metric depth given to clouds (nearest edge)
    double cloud_depth_m = 5000.0;     ///< ... and its spread through the cloud mask
    double sky_distance_m = 1.0e6;     ///< metric "infinity" for clear sky
};

struct AnalysisSettings {
    SunSettings sun;
    HorizonSettings horizon;
    CameraIntrinsicsSettings camera;
    SkySegmentSettings sky;
    CloudSettings clouds;
    DepthSettings depth;
};

/// Range checks of every field; invalid_argument names the field.
Status validate(const AnalysisSettings& settings);

}  // namespace sunshift::analysis
