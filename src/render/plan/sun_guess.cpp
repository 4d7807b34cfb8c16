// A sunless photo's sun, guessed from its sky (beyond the paper, which needs the sun's
// position). The relight needs an original sun for the sky rendered "as in the photo" and
// for the light on the foreground; a sunless dusk photo relit from a default afternoon sun
// turns darker as the sun goes up. What the photo's sky says about the sun's height:
//  - brightness: a camera exposes a daytime sky to a linear mean of ~0.15-0.5; a twilight
//    sky, even after auto exposure (which the foreground's lights and the wish to keep the
//    mood limit), stays near 0.03-0.1. Linear sky luminance Y maps to elevation by
//    log-interpolation through the knots (0.04, -2), (0.08, 2), (0.15, 10), (0.25, 35):
//    below the civil twilight's -2 degrees the sky is only dimmer, above 35 only bluer.
//  - colour: the low sun's light crosses ~40 air masses and reaches the sky reddened, so a
//    sky whose mean red reaches its blue (R / B >= 1, and red 5 % above green: a grey
//    overcast is neutral) is lit by a sun below ~8 degrees, R / B >= 1.3 below ~4 (golden
//    hour). A purple sky (red above green, and green below
//    65 % of the mean of red and blue: reddened light over the blue of ozone's Chappuis
//    absorption, the "blue hour") is a sun below the horizon, -2 degrees. A deep blue day
//    sky has little green but less red.
// The cues are documented rules of thumb, not a fit; --original-sun overrides them.
#include <sunshift/render/relight.h>

#include <algorithm>
#include <cmath>

namespace sunshift::render {

double guess_sun_elevation(const std::array<double, 3>& m) {
    const double y = 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2];
    if (!(y > 0.0)) return -2.0;
    constexpr double kY[] = {0.04, 0.08, 0.15, 0.25}, kE[] = {-2.0, 2.0, 10.0, 35.0};
    double e = kE[0];
    if (y >= kY[3]) {
        e = kE[3];
    } else if (y > kY[0]) {
        int i = 0;
        while (y > kY[i + 1]) ++i;
        const double t = std::log(y / kY[i]) / std::log(kY[i + 1] / kY[i]);
        e = kE[i] + t * (kE[i + 1] - kE[i]);
    }
    const double rb = m[2] > 0.0 ? m[0] / m[2] : 1.0;
    const bool warm = m[1] > 0.0 && m[0] >= 1.05 * m[1];  // grey overcast has R = G = B
    if (warm && rb >= 1.3) e = std::min(e, 4.0);
    else if (warm && rb >= 1.0) e = std::min(e, 8.0);
    if (m[0] > m[1] && m[1] < 0.65 * 0.5 * (m[0] + m[2])) e = std::min(e, -2.0);
    return e;
}

}  // namespace sunshift::render
