// Scene: everything the analysis of one photograph gives to rendering, and its on-disk bundle.
//
// The bundle is a folder anyone can open and hand-edit: scene.json (schema in the README,
// versioned by kSceneSchemaVersion) and the maps as ordinary images (sky_mask.png,
// sky_alpha.png, cloud_mask.png, depth.exr, depth_refined.exr) plus overlay.png for people.
// load_scene() reads them back, so a painted cloud mask is honoured; it refuses a bundle
// whose photo changed (content hash) or whose maps have the wrong size.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <sunshift/analysis/settings.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/status.h>

namespace sunshift::analysis {

inline constexpr int kSceneSchemaVersion = 1;

/// The sun as seen in the photo.
struct SunObservation {
    bool present = false;       ///< a sun (disc or glare) was found or clicked
    std::string source;         ///< "click", "auto" or "none"
    double x = 0.0, y = 0.0;    ///< centroid, pixels
    double radius_px = 0.0;     ///< apparent radius sqrt(area / pi)
    std::int64_t area_px = 0;   ///< pixels in the sun mask
    bool clipped = false;       ///< more than half of its pixels are saturated
    double clipped_fraction = 0.0;
    double confidence = 0.0;    ///< 1 for a click; detector score for auto
    double peak_luminance = 0.0;  ///< display luminance of the brightest pixel, [0, 1]
    /// Automatic detection's glow test (sun.cpp), in [-1, 1]: how consistently the sky's
    /// luminance falls off around the candidate; below SunSettings::min_falloff it was
    /// rejected as a glint. 1 for a click; 0 for no candidate or one with too little sky
    /// around it to test.
    double falloff = 0.0;
    /// Automatic detection's smoothness test (sun.cpp), in [0, 1], -1 untestable: the share of
    /// rays from the candidate whose glow falls without a single large step (a cloud's edge);
    /// 1 for a click.
    double smoothness = -1.0;
    /// Automatic detection's aureole test (sun.cpp): the sky's display luminance and warmth
    /// (R - B) / (R + B) at 1.5 radii from the sun minus at 4 radii; drop -1 untestable or
    /// not measured (a click, an HDR photo's radiance).
    double aureole_drop = -1.0;
    double aureole_warming = 0.0;
    /// HDR photos (sun_radiance.cpp): the sky's peak linear luminance over its median; 0 when
    /// the photo holds no radiance above display white (8-bit) or the sun was clicked.
    double radiance_ratio = 0.0;
    /// No sun found automatically (source "none"): the best-shaped bright candidate's seed
    /// (its brightest pixel), -1 without one. A sun seen through branches is a round
    /// clipped blob whose glow cannot be tested (the branches hide the sky around it, falloff
    /// 0), and the CLI then asks for --sun (the best-shaped blob need not be the sun: through
    /// branches its glare merges with the sky's and is no longer round).
    double candidate_x = -1.0, candidate_y = -1.0;
};

/// A lens-flare ghost of the photo's sun over the foreground (analysis/flare_ghosts.cpp):
/// light reflected between the lens's surfaces lands as coloured discs and blobs on the line
/// through the sun and the image centre. It belongs to the photo's sun: once the sun moves,
/// the render takes it off the ground (and draws the new sun's flare with --flare).
struct FlareGhost {
    double x = 0.0, y = 0.0;  ///< centre, pixels
    double radius_px = 0.0;   ///< radius of its disc
    double score = 0.0;       ///< its light over the surroundings' texture (detector units)
    /// Its additive light, linear photo units, per ring of kGhostRingStep radii from the
    /// centre and per sector of 360 / kGhostSectors degrees (sector 0 centred on +x, counted
    /// towards +y): index ((ring * kGhostSectors) + sector) * 3 + channel. Non-negative and
    /// non-increasing outward in each sector, 0 in the last ring. Sectors, because a ghost's
    /// colours are not rotationally symmetric (a cyan top over an amber bottom).
    std::vector<float> profile;
    static constexpr int kGhostRings = 16;
    static constexpr int kGhostSectors = 8;
    static constexpr double kGhostRingStep = 0.125;
    static constexpr std::size_t profile_size() { return std::size_t(kGhostRings) * kGhostSectors * 3; }
};

/// The horizon as the paper parameterises it, plus the equivalent crossings.
struct Horizon {
    /// Angle of the line with the image x-axis, degrees, positive when it descends to the
    /// right (image y grows downwards).
    double theta_deg = 0.0;
    /// Signed distance of the line from the image centre, pixels, positive below it.
    double rho_px = 0.0;
    double y_left_px = 0.0;   ///< where the line crosses x = 0
    double y_right_px = 0.0;  ///< where the line crosses x = width
    /// "override", "line" (a straight sky border: sea, plain), "skyline" (lowest sky of an
    /// irregular border, assumed level), "none" (no sky: at the top edge) or "sky_only".
    std::string method;
    double support = 0.0;     ///< fraction of border columns on the line (method "line")
    /// How far the estimate can be trusted, [0, 1]: override 1, line 0.5-1, skyline 0.4,
    /// sky only 0.1 (a guess), none 0 (horizon.cpp).
    double confidence = 0.0;
};

/// Camera orientation and field of view derived from the horizon (paper 4.3).
struct CameraEstimate {
    double roll_deg = 0.0;
    double pitch_deg = 0.0;
    double vfov_deg = 80.0;
    std::string vfov_source;  ///< "flag", "exif" or "default"
};

/// Sky segmentation outcome (besides the maps).
struct SkyStats {
    double threshold = 0.0;      ///< chosen gradient threshold t
    double energy = 0.0;         ///< J_t at the optimum
    double sky_fraction = 0.0;   ///< of the image, binary mask
    std::string status;          ///< "ok", "no_sky" or "all_sky"
    std::int64_t refined_to_ground = 0;  ///< pixels above the border made ground
    std::int64_t refined_to_sky = 0;     ///< pixels below the border made sky
    std::int64_t extended = 0;  ///< pixels the border extension added (sky_extend.cpp)
    std::int64_t path_moved = 0;  ///< rows the optimal path moved the border by, summed (sky_path.cpp)
    std::int64_t haze = 0;        ///< rows of hazy land above the border given to the ground, summed (haze_band.cpp)
    std::int64_t land = 0;        ///< rows of distant land in the sky given to the ground, summed (land_band.cpp)
    std::int64_t cut = 0;       ///< sweep sky below a shore line removed as a reflection
    bool cloud_ground = false;  ///< what the sweep called ground was taken for cloud (sky_extend.cpp)
};

struct CloudStats {
    double threshold = 0.0;      ///< tau used
    std::string method;          ///< "unimodal", "mce", "unimodal_blue" (MCE's cloud class blue), "smooth_gradient" or "flag"
    double ratio_std = 0.0;      ///< std(lambda_N) over sky pixels
    double cloud_class_mean = -1.0;  ///< MCE: mean lambda_N of the class below its tau (-1 unmeasured)
    double gradient_r2 = -1.0;   ///< MCE: variance share of lambda_N a quadratic explains (-1 unmeasured)
    double cloud_fraction = 0.0; ///< of the sky pixels (after the texture correction)
    bool texture_applied = false;   ///< the texture correction ran (enough clear sky)
    double clear_texture = 0.0;     ///< T_clear: clear sky's texture floor (8-bit units)
    std::int64_t to_cloud_px = 0;   ///< textured "clear" pixels made cloud
    bool shade_applied = false;     ///< the shade correction found dark cloud
    double shade_contrast = 0.0;    ///< bright / dark class mean blue of the clear sky
    double shade_edge = 0.0;        ///< median |grad ln B| x height at the classes' boundary
    std::int64_t shade_to_cloud_px = 0;  ///< dark "clear" pixels made cloud
};

/// Colour statistics for recolouring (paper 6.1, 6.2), linear Rec.709.
struct ColorStats {
    std::array<double, 3> sky_mean{};         ///< mean linear RGB over sky (alpha-weighted)
    std::array<double, 3> foreground_mean{};  ///< over foreground
    std::array<double, 3> sky_lab_mean{};     ///< l alpha beta means over sky (Reinhard 2001)
    std::array<double, 3> sky_lab_std{};      ///< ... and standard deviations
    double sun_power = 0.0;  ///< sum of linear luminance over the sun mask / image pixels
};

struct DepthInfo {
    std::string source;   ///< "classical", "file", "model"
    double near_m = 0.0;  ///< foreground depth range, metres
    double far_m = 0.0;
};

struct Scene {
    // The photo.
    /// As given to the analysis; a bundle stores a relative path relative to its own folder
    /// (so it renders from any working directory), see resolve_photo_path.
    std::string photo_path;
    std::string photo_hash;     ///< content hash of the file (16 hex digits)
    int width = 0, height = 0;  ///< upright size

    SunObservation sun;
    std::vector<FlareGhost> ghosts;  ///< the photo sun's lens-flare ghosts on the ground
    Horizon horizon;
    CameraEstimate camera;
    SkyStats sky;
    CloudStats clouds;
    ColorStats stats;
    DepthInfo depth_info;
    AnalysisSettings settings;  ///< every threshold used (the chosen ones are above)

    // Maps, all width x height, 1 channel.
    ImageF sky_mask;       ///< binary: 1 = sky
    ImageF sky_alpha;      ///< soft sky alpha in [0, 1]
    ImageF sun_mask;       ///< binary: 1 = sun pixel
    ImageF cloud_binary;   ///< HYTA: 1 = cloud (sky pixels only)
    ImageF cloud_mask;     ///< soft cloud mask in [0, 1]
    ImageF depth;          ///< metric depth, metres (sky = DepthSettings::sky_distance_m)
    ImageF depth_refined;  ///< paper figure 10: normalised, inverted (far = high)
};

/// Hash of a file's bytes (64-bit, 16 hex digits); bad_input if it cannot be read.
Status file_content_hash(const std::string& path, std::string& hash);

/// Write the bundle into `dir` (created if needed), with overlay.png drawn over
/// `linear_photo` (skipped when it is empty). Every file is written atomically, scene.json
/// last.
Status save_scene(const std::string& dir, const Scene& scene, const ImageF& linear_photo,
                  const ExecContext& ctx = {});

/// Read a bundle back. The photo is re-hashed when `check_photo` and must match; maps must
/// have the scene's size; a missing map is an error naming it.
Status load_scene(const std::string& dir, Scene& scene, bool check_photo = true,
                  const ExecContext& ctx = {});

/// The file of a loaded bundle's photo: an absolute path as it is; a relative one against
/// the bundle folder `dir`, or (bundles written before paths were stored that way) against
/// the working directory when only that exists.
std::string resolve_photo_path(const std::string& dir, const Scene& scene);

/// An RGB picture for people: the photo with sky tinted blue, clouds tinted white, the sun
/// mask yellow and the horizon in red.
ImageF debug_overlay(const ImageF& linear_photo, const Scene& scene);

}  // namespace sunshift::analysis
