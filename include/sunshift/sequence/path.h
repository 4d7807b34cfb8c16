// The sun's path over a sequence: keyframes of the new sun, interpolated per frame.
//
// A key is a frame and either the sun's camera-relative elevation and azimuth (degrees;
// azimuth 0 = the view direction, positive to the right, as `render --sun-elevation/-azimuth`)
// or an image point (photo pixels, as `render --sun-to`). All keys of a path are of one kind.
// Between keys the values are interpolated with the easing: linear, or smooth (smoothstep
// 3u^2 - 2u^3: the sun eases in and out of each key); before the first key and after the last
// the end keys hold.
#pragma once

#include <string>
#include <vector>

#include <sunshift/core/status.h>
#include <sunshift/render/settings.h>

namespace sunshift::sequence {

struct SunKey {
    int frame = 1;
    bool pixel = false;     ///< image point (a, b) = (x, y); else (elevation, azimuth)
    double a = 0.0, b = 0.0;
};

enum class Ease { linear, smooth };

struct SunPath {
    std::vector<SunKey> keys;  ///< sorted by frame, at least two, frames distinct
    Ease ease = Ease::smooth;
};

/// "F:EL,AZ" (angles) or "F:px:X,Y" (an image point).
Status parse_key(const std::string& text, SunKey& out);
/// "linear" or "smooth".
Status parse_ease(const std::string& text, Ease& out);
/// {"ease": "smooth", "keys": [{"frame": 1, "elevation": 30, "azimuth": -10},
///                             {"frame": 240, "elevation": -2, "azimuth": 5}]}
/// (or "x"/"y" instead of elevation/azimuth).
Status load_path_json(const std::string& file, SunPath& out);
/// Sort and check the keys (at least two, distinct frames, one kind).
Status validate(SunPath& path);

/// The sun placement of `frame` on the path (after validate()).
render::SunSettings sun_at(const SunPath& path, int frame, const render::SunSettings& base);

}  // namespace sunshift::sequence
