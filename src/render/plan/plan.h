// Internal: what a RelightPlan holds, and the per-pixel pieces shared by the plan and the
// frame (see relight.cpp for the method).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <glm/vec3.hpp>

#include <sunshift/clouds/volume.h>
#include <sunshift/core/camera.h>
#include <sunshift/lighting/shadow_map.h>
#include <sunshift/render/relight.h>

namespace sunshift::render {

/// A colour field sampled every 2^shift pixels (node (i, j) at pixel (i step, j step)),
/// bilinear in between. Holds the colour transfer f of a 1/4-size render: f costs three logs
/// and three powers a pixel, and the renders are smooth (the sun disc is its own layer; the
/// narrowest feature, the Mie aureole, is several degrees wide). Step 8 px for frames of
/// 1024 px and more (0.4-0.8 degree), 4 px below.
struct CoarseGrid {
    int shift = 2, step = 4;
    int gw = 0, gh = 0;
    ImageF values;  ///< gw x gh x channels

    /// The step for a w x h frame.
    static int shift_for(int w, int h) { return std::max(w, h) >= 1024 ? 3 : 2; }

    // Frame pixel (x, y) lies between nodes x >> shift and the next (always in range: the
    // grid has ceil(w / step) + 1 nodes), weight (x & (step - 1)) / step on the second; the
    // frame interpolates a row at a time (relight.cpp).
};

/// The transfer f applied to a small (1/kSmallFactor) render, on the CoarseGrid of a
/// w x h frame.
CoarseGrid transfer_grid(const ImageF& small_render, const LabTransfer& f, int w, int h, const ExecContext& ctx);

/// Sample a grid of image nodes every `step` pixels, each holding `bins` distance bins
/// log-spaced over [near, far] of `per_bin` floats: bilinear in the image, linear in log
/// distance, at pixel (x, y) and `depth_m` (clamped to the range); `per_bin` floats to `out`.
void sample_log_distance_grid(const ImageF& values, int step, double near, double far, int bins, int per_bin, int x,
                              int y, float depth_m, float* out);

/// In-scattered radiance between the camera and a point (aerial perspective), tabulated on
/// image nodes every kStep pixels x kBins distances log-spaced over [kNear, kFar] metres,
/// in photo units. Haze varies smoothly with the view direction; depth varies sharply, so
/// distance has its own axis and each pixel interpolates at its own depth.
struct AerialGrid {
    static constexpr int kStep = 32, kBins = 12;
    static constexpr double kNear = 100.0, kFar = 60000.0;
    int gw = 0, gh = 0;
    ImageF values;  ///< gw x gh x (kBins x 3)
    bool empty() const { return values.empty(); }
    /// In-scatter at pixel (x, y) for a point `depth_m` away.
    void sample(int x, int y, float depth_m, float out[3]) const;
};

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

    const ImageF* photo = nullptr;            ///< the photo at the plan's scale
    const analysis::Scene* scene = nullptr;   ///< its scene at the plan's scale
    const atmosphere::Sky* sky = nullptr;
    int scale = 1;                            ///< settings.quality.scale
    ImageF scaled_photo;                      ///< held when scale > 1 (photo points here)
    analysis::Scene scaled_scene;             ///< held when scale > 1 (scene points here)
    // The settings the plan depends on (relight() refuses others).
    double altitude_m = 0, default_elevation_deg = 0, default_azimuth_deg = 0, sun_size = 1;

    int w = 0, h = 0;
    CameraSettings camera_settings;
    PinholeCamera camera{CameraSettings{}, 1, 1};
    glm::dvec3 camera_pos{0.0};
    double cos_disc = 1.0;         ///< cosine of the (scaled) sun disc radius
    double disc_radius_px = 1.0;   ///< the disc's radius on the image, pixels

    double el0 = 0, az0 = 0;  ///< original sun, camera-relative degrees
    bool guess_original_sun = true;
    std::string original_sun;  ///< where el0, az0 come from: photo | guessed | default
    glm::dvec3 sun0{0.0};
    double vis0 = 0;                       ///< visible fraction of the original sun disc
    glm::dvec3 irradiance0{0.0};           ///< sun x vis + sky light on the foreground's surfaces
    double sun_power0 = 0;                 ///< vis x direct solar illuminance on those surfaces

    /// Every pixel has R = G = B (a black-and-white photo): the frame is made grey too, since
    /// the atmosphere's colour has nothing to land on in a monochrome picture.
    bool grayscale = false;
    /// No photo value above 1 (display white): the photo is display-referred and a channel at
    /// white is clipped, its radiance only bounded from below (clip_weight).
    bool display_referred = true;
    bool has_sky = false;
    double sky_weight = 0;                 ///< sum of the sky alpha
    std::array<double, 4> photo_sky{};     ///< alpha-weighted photo sky sum (r, g, b, sum a)
    double exposure = 1;                   ///< e: render units -> photo units
    ImageF cr0;                            ///< sky at the original sun, 1/4 size, x e
    ImageF alpha_small;                    ///< sky alpha, 1/4 size
    LabTransfer transfer;                  ///< f
    CoarseGrid f0;                         ///< f(cr0) on the frame's coarse grid
    std::vector<ImageF> alpha_pyramid;     ///< Gaussian pyramid of the sky alpha
    /// The foreground's colours pushed under the sky (push-pull), 1/4 size; empty: no sky.
    ImageF foreground_fill;
    /// At 1/4 size (kSmallFactor), 2 channels. 0: the cloud cover for the frame's split
    /// between relit photo clouds and the moved clear sky: the soft cloud mask blurred (sigma
    /// 2 % of the frame height) and normalised by the sky alpha's blur (cloud_cover): the
    /// mask's own edges are hard wherever HYTA misjudges haze or twilight gradients, and the
    /// split showed them. 1: the part of it that is the photo sun's halo, cover x
    /// exp(-(max(0, d - 2 f) / 4 r)^2), d the distance from the photo's sun, f the radius of
    /// its fill, r its radius (HYTA calls a bright hazy halo cloud); once the sun moves it
    /// counts as clear sky. A wide, smooth
    /// weight: a window's edge showed as a disc or a crescent where clear sky and kept clouds
    /// met. 0 without a sun (has_cloud_halo false).
    ImageF cloud_split;
    /// The "cloud" at the photo's sun is its halo: the sky 4-8 sun radii around is at most 60 %
    /// cloud (plan.cpp, glare layer). Then the halo leaves the sky whole once the sun moves.
    bool has_cloud_halo = false;
    /// The photo's sun and its glare as a layer (3 channels, photo units, on its crop): the
    /// photo minus its glare-free sky there (see plan.cpp). Removed from the photo's sky and
    /// added back at the new sun's position when the sun moves.
    MapCrop glare;
    /// The same glare's veil over the foreground (3 channels, photo units, same crop):
    /// (1 - alpha) min(H(d), 0.7 photo), H the sky's radial halo profile. Lens veiling glare
    /// and the sunlit haze in front of a backlit ridge lie on the ground as on the sky; taken
    /// off the foreground (times the move) when the sun moves, at most 70 % of a pixel.
    MapCrop glare_foreground;
    /// The photo sun's lens-flare ghosts over the ground (3 channels, photo units, on the
    /// crop that holds them; empty without ghosts): taken off the foreground with the veil.
    MapCrop flare_ghosts;
    /// Its radial mean profile as a screen layer, G / (1 - B) in [0, 1] (1 on the clipped
    /// core; per channel, bins of glare_bin_px from the sun's centre over sky pixels,
    /// non-increasing): the glare drawn around a moved sun after the tone map, symmetric so
    /// that no skyline that cut the photo's glare moves with it.
    std::vector<float> glare_profile;      ///< bins x 3
    double glare_bin_px = 1;
    double glare_radius_px = 0;            ///< outer radius of the glare window (2.5 sun radii)
    double sun_radius_px = 0;              ///< the sun radius r the window is made from
    double sun0_px = 0, sun0_py = 0;       ///< the photo's sun, pixels
    glm::dvec3 sun_disc_radiance0{0.0};    ///< radiance at the original disc centre

    // Clouds (plan/clouds.cpp; the clouds pass). Made for settings.clouds.mode (the plan
    // depends on it) unless that is "off".
    std::string clouds_mode = "off";
    std::shared_ptr<const clouds::CloudNoise> cloud_noise;  ///< the sampling noise
    /// keep and add: a structureless volume (shape 1 everywhere) for the photo's own clouds:
    /// their structure is the photo's; the volume's noise, imprinted through the ratio, drew
    /// swirls on smooth skies the cloud mask took for cloud (a dark dawn, a haze band).
    std::shared_ptr<const clouds::CloudNoise> slab_noise;
    /// Coverage of the light samples of the photo's clouds, 1/4 size: the soft cloud mask's
    /// 4 x 4 means over the sky, the cloud cover (cloud_split) under the foreground (the
    /// light rays pass above it), so that cloud near the skyline still shades.
    ImageF cloud_light_cover;
    ImageF added_mask;         ///< add: the painted coverage at the frame's size, 1 channel (empty: procedural)
    ImageF added_light_cover;  ///< ... its 4 x 4 means
    /// remove, procedural, paper: the photo's clear sky under its clouds, 1/4 size, 3
    /// channels: the ratio photo / cr0 over the clear sky (alpha (1 - cloud) weighted 4 x 4
    /// means) pushed under the clouds (push-pull), times cr0, so the fill keeps the
    /// rendered sky's gradient (brighter toward the horizon and the sun) and the photo's
    /// colour at the cloud's edges.
    ImageF clear_fill;

    // Lighting (plan/lighting.cpp; passes shadows and shafts), made when the settings ask for
    // shadows or shafts (the plan depends on both flags).
    bool lighting_shadows = false, lighting_shafts = false;
    lighting::SceneGeometry geometry;  ///< the foreground's surface points
    ImageF visibility0;                ///< sun visibility per pixel at the original sun (shadows)
    int shaft_step = 4;                ///< frame pixels per shaft node
    double shaft_far_m = 0;            ///< the shafts' reach along a view ray
    ImageF shaft_keep0;                ///< shaft nodes at the original sun (3 channels)
    /// The photo's clouds as they cast shadows: cloud_light_cover without the photo sun's halo
    /// (the cloud_split's halo part, when has_cloud_halo): HYTA calls a bright halo cloud, and
    /// that "cloud" sat exactly toward the sun, shading all the air in front.
    ImageF caster_cover;
    /// The cloud volume's settings the plan's shadows and shafts were made with.
    clouds::CloudVolumeSettings lighting_volume;
    double lighting_coverage = 0;

    bool aerial_requested = false;         ///< the setting
    bool hemisphere_normals = true;        ///< foreground_normals == "hemisphere"
    bool aerial_perspective = false;       ///< ... and a depth map to apply it with
    AerialGrid aerial0;                    ///< in-scatter at the original sun (if enabled)
    double log_photo = 0, log_samples = 0; ///< sum of log2(1e-4 + L) of the photo, every 2nd pixel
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
/// The two parts of ground_irradiance: the direct sun (unoccluded) and the sky.
void surface_light(const RelightPlan::Data& p, const glm::dvec3& sun, glm::dvec3& direct, glm::dvec3& diffuse);

/// The aerial-perspective grid of the plan's camera for a sun direction.
AerialGrid aerial_grid(const RelightPlan::Data& p, const glm::dvec3& sun, const ExecContext& ctx);

/// How much of a pixel the foreground fill replaces, from its sky alpha: 0 up to 0.02,
/// 1 from 0.3 on (the soft edge's sky side and the sky).
float foreground_hole(float alpha);

/// The cloud cover of the sky around each pixel, for the frame's cloud/clear split: the soft
/// cloud mask blurred (Gaussian, sigma_px) and divided by the sky alpha's blur (normalised
/// convolution), at 1/4 size. The mask is limited to the sky alpha, so its plain blur fell
/// toward 0 along the skyline: a band of "clear" sky took the rendered sky there.
/// The sun mask's pixels (may be empty) carry no weight (the analysis clears the cloud mask
/// there, and a large sun would read as a clear hole in an overcast); places without support
/// take the cover around them (push-pull).
ImageF cloud_cover(const ImageF& cloud_mask, const ImageF& sky_alpha, const ImageF& sun_mask, double sigma_px,
                   const ExecContext& ctx);

/// The cloud part of the plan (plan/clouds.cpp): noise, light coverage, added mask, clear fill.
Status plan_clouds(RelightPlan::Data& p, const RelightSettings& settings, const CloudResources* resources,
                   const ExecContext& ctx, StageTimings* timings);

/// Visible fraction of the disc from the sky alpha alone (the clouds pass multiplies it by
/// the volume's transmittance toward the sun).
double disc_visibility_alpha(const RelightPlan::Data& p, const glm::dvec3& sun, double el_deg);

/// The scene of a photo box-downsampled by k: maps averaged over k x k blocks (the binary ones
/// thresholded at one half), pixel positions and sizes divided by k, angles kept.
analysis::Scene scene_at_scale(const analysis::Scene& scene, int k, const ExecContext& ctx);

/// Pyramid levels a frame at quality scale k has fewer than the full one, log2(k): the bands
/// then span the same photo pixels at every scale.
inline int blend_level_drop(int k) { return k >= 8 ? 3 : k >= 4 ? 2 : k >= 2 ? 1 : 0; }

/// invalid_argument unless `settings` agree with the plan's in what the plan depends on.
Status check_plan_settings(const RelightPlan::Data& plan, const RelightSettings& settings);

/// How clipped a display-referred photo's value v (linear) is: 0 up to 0.90, 1 from 0.98
/// (8-bit 250 of 255; JPEG ringing keeps a white sky a few codes under 255), smooth between.
/// Such a value records only a lower bound of its radiance. Near the photo's sun the
/// rendered sky f0 (the aureole) is above it, and the sky layer's ratio R = f1 / f0 divides
/// by f0 + w (min(f0, v) - f0) (on luminance, w this weight x near_photo_sun x the move)
/// instead: the sky recorded white, not the aureole, and dividing by the aureole turned the
/// clipped glow into a dark disc once the sun moved.
inline float clip_weight(float v) {
    const float u = std::clamp((v - 0.90f) * (1.0f / 0.08f), 0.0f, 1.0f);
    return u * u * (3.0f - 2.0f * u);
}

/// How near pixel (x, y) is to the photo's sun for the bounds on the old light (clip_weight,
/// the clouds pass's unrecorded peak): 1 within 6 sun radii r (sun_radius_px), 0 from 8 r
/// (the glare window's taper), smooth between; 0 without a sun in the photo. The models'
/// peak toward the sun (the sky's aureole, the clouds' forward scattering) is what a photo
/// does not record; elsewhere the ratio of the models is trusted as it is.
inline float near_photo_sun(const RelightPlan::Data& p, double x, double y) {
    if (p.sun_radius_px <= 0.0) return 0.0f;
    const double dx = x - p.sun0_px, dy = y - p.sun0_py;
    const double radii = std::sqrt(dx * dx + dy * dy) / p.sun_radius_px;
    const double u = std::clamp((8.0 - radii) / 2.0, 0.0, 1.0);
    return float(u * u * (3.0 - 2.0 * u));
}

/// The plan finds the photo's sun in cloud: the photo has a cloud cover and the sky 4-8 sun
/// radii around its sun is mostly cloud (has_cloud_halo false). Its disc is then the cloud's
/// glow, where the analysis cleared the cloud mask.
inline bool sun_in_cloud(const RelightPlan::Data& p) { return !p.cloud_split.empty() && !p.has_cloud_halo; }

/// The cloud share the paper's clouds (--clouds paper) render at a pixel: its soft cloud mask
/// m, or all of the photo's sun disc (sun mask value sun) for a sun in cloud: the paper's
/// clouds, rendered only inside the mask, left a disc of clear sky there.
inline float paper_share(const RelightPlan::Data& p, float m, float sun) { return sun_in_cloud(p) ? std::max(m, sun) : m; }

/// Rec.709 luminance of a linear colour in double.
inline double luminance_of(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

/// Camera-relative azimuth and elevation (degrees) of a world direction.
void az_el(const glm::dvec3& d, double& az_deg, double& el_deg);

}  // namespace sunshift::render
