// The lens flare (paper 7.4's "sun-flare"): light the lens scatters from a bright sun,
// drawn over the tone-mapped frame (display-linear, so its look does not depend on the
// exposure), in three parts:
//   ghosts     reflections between lens elements, imaged along the line from the sun through
//              the image centre c: ghost i at c + m_i (sun - c) (m_i in [-1.6, 0.6], negative:
//              across the centre), radius r_i, an aperture polygon of `blades` sides (round
//              for 0) with a soft edge and a brighter rim, tinted by the coatings (a fixed
//              table of warm and cool tints);
//   halo       a thin ring of radius 0.4 h around the sun, its red edge outside its blue one
//              (the dispersion of the ring's reflection), profile (1 - t^2 / 9)^4 (t the
//              distance from the ring in widths of 0.012 h: a Gaussian's shape, no exp);
//   starburst  diffraction at the aperture's blades: 2 k spikes from the sun (k = blades for
//              odd blades, blades / 2 for even ones), |cos(k phi)|^48 e^(-r / L) min(1, 0.02 h / r) (1 - (r / 1.5 L)^2)^2,
//              L = 0.18 h, out to 1.5 L.
// Everything is scaled by strength x the visible fraction of the sun's disc (0 behind the
// foreground, a cloud or the horizon) x a brightness b = clamp(log10(L_sun / L_sky) / 5, 0, 1)
// (the disc's luminance over the mean sky's: about 1e5 from noon to a sun a degree up, less as
// the atmosphere extinguishes it), and faded as the sun leaves the frame (Gaussian in the
// distance outside, sigma 0.25 h). The colour is the sun's radiance normalised to a maximum
// channel of 1.
#pragma once

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/lighting/settings.h>

namespace sunshift::lighting {

struct FlareInput {
    double sun_x = 0, sun_y = 0;  ///< the sun's image point, pixels (may lie outside the frame)
    float colour[3] = {1, 1, 1};  ///< the sun's colour (any scale)
    double visible = 1.0;         ///< visible fraction of its disc, [0, 1]
    double brightness = 1.0;      ///< b above, [0, 1]
};

/// The overall weight of the flare: strength x visible x brightness x the frame fade.
double flare_weight(const FlareInput& in, const FlareSettings& settings, int width, int height);

/// Add the flare F to `image` (3 channels, display-linear) as a screen layer, o + F (1 - o)
/// (F and o clamped to [0, 1] in it: light the lens adds cannot push past white); returns
/// the weight used (0: nothing drawn).
double add_flare(ImageF& image, const FlareInput& in, const FlareSettings& settings, const ExecContext& ctx);

}  // namespace sunshift::lighting
