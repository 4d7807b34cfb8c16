// Settings of the relit frame, one struct per pass (src/render/passes/), gathered in
// RelightSettings. Every field has its unit and range; validate() names the field it refuses.
// The CLI (`sunshift render`) is the only code that fills them from flags.
#pragma once

#include <cstdint>
#include <string>

#include <sunshift/clouds/settings.h>
#include <sunshift/core/status.h>
#include <sunshift/lighting/settings.h>

namespace sunshift::render {

/// Where the new sun goes.
enum class SunPlacement {
    original,   ///< where the photo's sun is (or the default sun of a sunless photo)
    pixel,      ///< --sun-to X,Y: through that image point (may lie outside the frame)
    angles,     ///< --sun-elevation / --sun-azimuth relative to the camera (azimuth 0 = view)
    delta,      ///< --sun-delta dEl,dAz from the original sun
};

/// The new sun (passes sun_placement and sun_disc) and the photo's own (the plan).
struct SunSettings {
    SunPlacement placement = SunPlacement::original;
    double x_px = 0.0, y_px = 0.0;                  ///< pixel placement, frame pixels
    double elevation_deg = 0.0, azimuth_deg = 0.0;  ///< angles (degrees, [-90, 90] x any), or deltas
    /// Sun of a photo without one (its "original" position): behind the camera, high, so
    /// the visible sky is lit as on a clear afternoon...
    double default_elevation_deg = 45.0, default_azimuth_deg = 180.0;
    /// ... at the elevation guess_sun_elevation reads from the photo's sky, when it has one.
    bool guess_original = true;
    double size = 1.0;  ///< disc size scale, (0, 50]
    bool disc = true;   ///< draw the new sun's disc (sun_disc pass)
};

/// The rendered sky (sky_render pass) and the plan's camera.
struct SkySettings {
    double altitude_m = 10.0;  ///< camera above the ground, [0, 1e5] m
};

/// Colour transfer of the sky (transfer pass, paper 6.1).
struct TransferSettings {
    bool enabled = true;  ///< off: the rendered sky only (t = 1)
    /// t = 1 - exp(-(angle / scale_deg)^2): how far the sky moves from the photo's (t = 0) to
    /// the rendered one (t = 1) as the sun moves by `angle`. (0, 180] degrees.
    double scale_deg = 25.0;
    /// How f treats the new render's change of mean (lαβ) from the render at the original
    /// sun: "full" passes it through unscaled (the sky brightens and reddens as the
    /// atmosphere says), "scaled" applies f's per-channel std ratio to it as well (a
    /// uniform photo sky then hardly changes). See passes/transfer.cpp.
    std::string shift = "full";
};

/// Foreground recolouring (foreground pass, paper 6.2).
struct ForegroundSettings {
    /// Foreground gain: "irradiance" (sun + sky light on the ground, new / original, per
    /// channel) or "sky" (eq. 13's colour, irradiance luminance). See passes/foreground.cpp.
    std::string gain = "irradiance";
    /// Surfaces the foreground's light falls on: "hemisphere" (normals spread uniformly over
    /// the upper hemisphere: direct light x (1 + sin e) / 4, sky light x 3/4) or "up" (a
    /// horizontal ground: direct light x sin e). Used by the plan (plan.cpp).
    std::string normals = "hemisphere";
    bool hunt = true;  ///< Hunt-effect desaturation (eq. 14)
    /// Light whose fall drives it: "total" (visible sun + sky on the foreground) or "sun"
    /// (the paper's visible sun power: a hidden sun gives a grey foreground).
    std::string hunt_light = "total";
};

/// Aerial perspective on the foreground (aerial pass): the haze between the camera and each
/// point (the atmosphere's in-scattering, camera to point, from the scene's depth) is taken
/// out for the original sun and put back for the new one. Off by default.
struct AerialSettings {
    bool enabled = false;
};

/// The photo's glare carried to the moved sun (glare pass).
struct GlareSettings {
    bool enabled = true;  ///< off: the photo's sun and glare are taken out and not drawn again
};

/// Volumetric clouds (clouds pass, paper 5.2 and 7.2-7.3; include/sunshift/clouds/).
struct CloudSettings {
    /// What becomes of the photo's clouds:
    ///  keep        they stay (their structure is the photo's) and take the new light: the
    ///              photo's cloud pixels times the ratio of the volume's radiance (clouds and
    ///              the sky behind them) at the new and the original sun. The default.
    ///  paper       rendered clouds inside the soft mask, colour-transferred like the sky (the
    ///              paper's method, for comparison).
    ///  remove      the clear sky where they were.
    ///  add         kept, with rendered clouds added where `mask` (CloudResources) says, or,
    ///              without a mask, from the procedural coverage.
    ///  procedural  removed, and rendered clouds of `coverage` everywhere in the sky.
    ///  off         no volume: the photo's clouds relit by the clear sky's ratio (as before
    ///              the volume existed; no noise textures needed).
    std::string mode = "keep";
    double coverage = 0.5;  ///< procedural coverage, [0, 1] (about the cloudy fraction)
    clouds::CloudVolumeSettings volume;
    /// The march's resolution: one view ray a pixel (1), or a 2 x 2 or 4 x 4 block with a
    /// mask-aware upsample (2, 4); 0 chooses: 2 for keep, whose ratio is smooth (one ray per
    /// 2 x 2 pixels differs from one a pixel by 47 dB PSNR on the palm-island photo, at a
    /// quarter of the cost), 1 for the modes that show rendered clouds (2 in a reduced-scale
    /// frame, which also halves their view steps). [0, 1, 2, 4]
    int march_scale = 0;
    std::uint32_t frame = 0;  ///< frame number: the jitter's stream (sequences)
};

/// Merging the sky layer over the foreground (blend pass, paper 6.3).
struct BlendSettings {
    /// Bands of Burt & Adelson's Laplacian blend, counted at the photo's full size, [1, 4].
    /// 1: the soft sky alpha alone, out = fg + alpha (sky - fg) (in the compressed domain).
    /// More bands spread the seam over 2^levels pixels: the paper's smooth transition, at the
    /// price of a halo as wide around every thin thing in front of the sky, whose coarse bands
    /// are mostly the sky's (palm crowns, branches, masts and cranes came out as blurred dark
    /// blobs against a sunset: the band weights there are ~0.5 and the two layers differ most
    /// at low frequencies). The soft alpha (the guided filter of the sky mask) already follows
    /// the photo's own edges, so 1 is the default; 4 is the paper's.
    int levels = 1;
};

/// Tone mapping (composite and tone_map passes, paper 6.3).
struct ToneMapSettings {
    /// reinhard (2002 global) | reinhard-local (2002 dodging and burning) | none
    std::string op = "reinhard";
    /// How much the tone map re-exposes for the frame's brightness change, [0, 1] (0 keeps
    /// absolute changes, 1 normalises the log-average as Reinhard 2002 does).
    double adaptation = 0.5;
    double exposure_ev = 0.0;  ///< exposure change, stops, [-30, 30]
};

/// Resolution of the frame relative to the photo: 1 full, 2 half, 4 quarter (the preview).
/// The plan is made at that resolution (the photo and the scene's maps box-downsampled, the
/// camera and the sun scaled), so every pass works at it; each pass also sees it in the frame
/// state to pick its own internal sampling.
struct QualitySettings {
    int scale = 1;  ///< 1, 2 or 4 (`render --scale`); 8 too (the editor's preview of large photos)
};

/// Everything relight() needs besides the plan. The plan depends on sun (default sun, guess,
/// size), sky, foreground.normals, aerial and quality; relight() refuses a frame whose
/// settings differ from its plan's there.
struct RelightSettings {
    SunSettings sun;
    SkySettings sky;
    TransferSettings transfer;
    ForegroundSettings foreground;
    AerialSettings aerial;
    GlareSettings glare;
    CloudSettings clouds;
    BlendSettings blend;
    ToneMapSettings tone_map;
    /// Shadows, light shafts, lens flare (passes shadows, shafts, flare; lighting/settings.h).
    /// The plan depends on lighting.shadows and lighting.shafts.
    lighting::LightingSettings lighting;
    QualitySettings quality;
    bool keep_aovs = false;  ///< fill Frame::aovs with the layers the passes publish
};

/// Range checks; invalid_argument names the field.
Status validate(const RelightSettings& settings);

}  // namespace sunshift::render
