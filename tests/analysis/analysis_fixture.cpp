#include "analysis/analysis_fixture.h"

#include <algorithm>
#include <cmath>

#include <sunshift/core/color.h>
#include <sunshift/core/rng.h>

namespace sunshift::test {

double pixel_noise(int x, int y, std::uint64_t seed) {
    Rng rng(hash_key(seed, StageId::test, x, y, 0, 0));
    return rng.uniform_double() - 0.5;
}

ImageF synthetic_landscape(int w, int h, const std::function<double(double)>& skyline, std::uint64_t seed) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            const double n = pixel_noise(x, y, seed);
            if (y + 0.5 < skyline(x + 0.5)) {
                // Sky: deeper blue at the top, paler toward the skyline; faint noise.
                const double t = double(y) / h;
                p[0] = float(0.25 + 0.35 * t + 0.004 * n);
                p[1] = float(0.45 + 0.30 * t + 0.004 * n);
                p[2] = float(0.85 + 0.10 * t + 0.004 * n);
            } else {
                // Ground: dark, strongly textured.
                p[0] = float(std::clamp(0.30 + 0.25 * n, 0.0, 1.0));
                p[1] = float(std::clamp(0.32 + 0.25 * n, 0.0, 1.0));
                p[2] = float(std::clamp(0.12 + 0.10 * n, 0.0, 1.0));
            }
        }
    return img;
}

ImageF to_linear(const ImageF& display) {
    ImageF out(display.width(), display.height(), display.channels());
    for (std::size_t i = 0; i < display.size(); ++i)
        out.data()[i] = float(srgb_to_linear(display.data()[i]));
    return out;
}

}  // namespace sunshift::test
