// Internal: the passes of the frame, in the order relight() runs them (relight.cpp, kPasses).
// One file a pass in this folder; each says what it reads and writes (PassInfo) and the paper
// section it implements.
#pragma once

#include "render/pass.h"

namespace sunshift::render::passes {

const Pass& sun_placement();  ///< the new sun, how far it moved, its visibility
const Pass& sky_render();     ///< the sky for the new sun (5.1)
const Pass& transfer();       ///< colour transfer onto the new render (6.1)
const Pass& clouds();         ///< volumetric clouds and what becomes of the photo's (5.2, 7.2-7.3)
const Pass& shadows();        ///< shadow maps at the new sun, sun visibility per pixel (5.3)
const Pass& sun_disc();       ///< the new sun's disc (5.1)
const Pass& sky_layer();      ///< the relit sky C's (6.1, eq. 12, with the photo's sky kept)
const Pass& shafts();         ///< light shafts: the sky's in-scatter lost in shadow (5.3, 7.4)
const Pass& aerial();         ///< aerial perspective at the new sun (beyond the paper)
const Pass& foreground();     ///< foreground recolour + Hunt (6.2, eqs. 13-14)
const Pass& blend();          ///< Laplacian blend of sky and foreground (6.3)
const Pass& composite();      ///< HDR frame: the disc and the exposure; tone-map statistics
const Pass& tone_map();       ///< Reinhard 2002 photographic tone mapping (6.3)
const Pass& glare();          ///< the photo's glare around the moved sun (beyond the paper)
const Pass& flare();          ///< lens flare (7.4)
const Pass& monochrome();     ///< a black-and-white photo stays black and white

}  // namespace sunshift::render::passes
