// Cell statistics of the analysis stage (see cells.h).
#include "analysis/cells.h"

#include <algorithm>
#include <cmath>

#include "imaging/filters.h"

namespace sunshift::analysis::detail {

void cell_texture_colour(const ImageF& display, int f, const ExecContext& ctx, ImageF& texture, ImageF& colour) {
    const int w = display.width(), h = display.height();
    f = std::max(1, f);
    const int cw = (w + f - 1) / f, ch = (h + f - 1) / f;
    const ImageF grey = imaging::grey_of(display, ctx);
    texture = ImageF(cw, ch, 1, 0.0f);
    colour = ImageF(cw, ch, 3, 0.0f);
    imaging::parallel_ranges(ch, ctx, [&](int r0, int r1) {
        for (int r = r0; r < r1; ++r) {
            const int y0 = r * f, y1 = std::min(h, y0 + f);
            for (int c = 0; c < cw; ++c) {
                const int x0 = c * f, x1 = std::min(w, x0 + f);
                double t = 0.0, rgb[3] = {0, 0, 0};
                for (int y = y0; y < y1; ++y) {
                    const float* g = grey.row(y);
                    const float* gn = grey.row(std::min(h - 1, y + 1));
                    const float* p = display.row(y);
                    for (int x = x0; x < x1; ++x) {
                        const int xn = std::min(w - 1, x + 1);
                        t += std::fabs(g[xn] - g[x]) + std::fabs(gn[x] - g[x]);
                        for (int k = 0; k < 3; ++k) rgb[k] += p[3 * x + k];
                    }
                }
                const double n = double(y1 - y0) * (x1 - x0);
                texture.at(c, r, 0) = float(255.0 * t / n);
                for (int k = 0; k < 3; ++k) colour.at(c, r, k) = float(rgb[k] / n);
            }
        }
    });
    texture = imaging::box_filter(texture, 1, ctx);
}

}  // namespace sunshift::analysis::detail
