// Texture correction of HYTA's cloud mask (beyond the paper).
//
// HYTA separates clouds from clear sky by colour alone (lambda_N = normalised B / R), which
// is right for a daytime sky and wrong for grey-blue clouds: a storm deck's or dusk
// cumulus's shaded parts and the rims of most clouds keep B > R and read as clear, so a
// relight replaces them by rendered clear sky and the clouds thin out or vanish. Clear sky
// is smooth at every small scale (its colour changes over tens of degrees; only sensor
// noise and JPEG blocking are left), clouds are not. With T the local mean of
// |dg/dx| + |dg/dy| (g the 8-bit display grey) over a window of radius r = h / 150 (at
// least 2), where only pairs of sky pixels that HYTA calls clear count: the skyline adds
// nothing, nor does the edge of a cloud HYTA found (counted, it made a rim of false cloud
// r pixels wide around every cloud: cloud truth 0.868 -> 0.873 without it, the clear sky
// around the glare photo's cumulus 0.980 -> 0.993):
//  - T_clear, the 25th percentile of T over HYTA's clear pixels, is the sky's own noise
//    floor whatever the exposure or the JPEG quality;
//  - a clear pixel whose T exceeds max(k T_clear, T_clear + 1.5) is cloud (k =
//    settings.texture_factor, 3): cloud edges, cirrus, textured dark cloud; but only when
//    it is also paler (HSV saturation below 0.8 S_clear) or darker (value below 0.85
//    V_clear) than the clear sky, S_clear and V_clear the medians over HYTA's clear pixels.
//    A cloud whitens the sky or shades it; texture with the clear sky's own colour is the
//    sky's structure (JPEG blocking in a deep blue, faint cirrus too thin to matter). On
//    the cloud truth this keeps 9 900 of the lighthouse's 10 000 conversions and drops
//    14 000 false ones in the kite's deep blue and 3 100 around palm island's cumulus
//    (mean accuracy 0.873 -> 0.901, with the shade correction that follows).
// The reference needs HYTA's clear pixels to be at least 5 % of the sky (else nothing
// changes: an overcast is cloud already). The converse (a smooth "cloud" glow at twilight
// is clear) was tried and dropped: smooth overcast decks and fog whose colour HYTA splits
// pass the same test (storm, fog and partly cloudy photos lost 60-99 % of their cloud).
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "imaging/filters.h"

namespace sunshift::analysis {

void correct_clouds_by_texture(const ImageF& display, const ImageF& sky_mask, const CloudSettings& s,
                               const ExecContext& ctx, ImageF& cloud_binary, CloudStats& st) {
    const int w = display.width(), h = display.height();
    if (!s.texture || w < 3 || h < 3) return;
    // Gradient of pairs of clear sky pixels (8-bit units) and its validity.
    ImageF grad(w, h, 1, 0.0f), valid(w, h, 1, 0.0f);
    const auto grey = [&](int x, int y) {
        const float* p = display.pixel(x, y);
        return 255.0f * (0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]);
    };
    imaging::parallel_ranges(h - 1, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x + 1 < w; ++x) {
                if (sky_mask.at(x, y, 0) < 0.5f || sky_mask.at(x + 1, y, 0) < 0.5f ||
                    sky_mask.at(x, y + 1, 0) < 0.5f)
                    continue;
                if (cloud_binary.at(x, y, 0) > 0.5f || cloud_binary.at(x + 1, y, 0) > 0.5f ||
                    cloud_binary.at(x, y + 1, 0) > 0.5f)
                    continue;
                const float g = grey(x, y);
                grad.at(x, y, 0) = std::fabs(grey(x + 1, y) - g) + std::fabs(grey(x, y + 1) - g);
                valid.at(x, y, 0) = 1.0f;
            }
    });
    const int r = std::max(2, int(std::lround(h / 150.0)));
    const ImageF gsum = imaging::box_filter(grad, r, ctx);
    const ImageF vsum = imaging::box_filter(valid, r, ctx);
    // T where at least a third of the window is valid, else -1 (unknown). Per row: the sky
    // and clear counts and the clear pixels' T (every other pixel), joined in row order.
    ImageF tex(w, h, 1, -1.0f);
    std::vector<std::int64_t> row_sky(static_cast<std::size_t>(h), 0), row_clear(static_cast<std::size_t>(h), 0);
    std::vector<std::vector<float>> row_t(static_cast<std::size_t>(h)), row_s(row_t.size()), row_v(row_t.size());
    // HSV saturation and value of a display pixel.
    const auto sat_val = [&](int x, int y, float& sat, float& val) {
        const float* p = display.pixel(x, y);
        val = std::max({p[0], p[1], p[2]});
        sat = val > 0.0f ? (val - std::min({p[0], p[1], p[2]})) / val : 0.0f;
    };
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* gs = gsum.row(y);
            const float* vs = vsum.row(y);
            const float* m = sky_mask.row(y);
            const float* c = cloud_binary.row(y);
            float* t = tex.row(y);
            for (int x = 0; x < w; ++x) {
                if (vs[x] > 0.33f) t[x] = gs[x] / vs[x];
                if (m[x] < 0.5f) continue;
                ++row_sky[std::size_t(y)];
                if (c[x] > 0.5f) continue;
                ++row_clear[std::size_t(y)];
                if (((x ^ y) & 1) != 0) continue;
                if (t[x] >= 0.0f) row_t[std::size_t(y)].push_back(t[x]);
                float sat, val;
                sat_val(x, y, sat, val);
                row_s[std::size_t(y)].push_back(sat);
                row_v[std::size_t(y)].push_back(val);
            }
        }
    });
    std::int64_t sky = 0, clear = 0;
    std::vector<float> clear_t, clear_s, clear_v;
    for (int y = 0; y < h; ++y) {
        sky += row_sky[std::size_t(y)];
        clear += row_clear[std::size_t(y)];
        clear_t.insert(clear_t.end(), row_t[std::size_t(y)].begin(), row_t[std::size_t(y)].end());
        clear_s.insert(clear_s.end(), row_s[std::size_t(y)].begin(), row_s[std::size_t(y)].end());
        clear_v.insert(clear_v.end(), row_v[std::size_t(y)].begin(), row_v[std::size_t(y)].end());
    }
    if (sky == 0 || double(clear) < 0.05 * double(sky) || clear_t.empty()) return;
    std::nth_element(clear_t.begin(), clear_t.begin() + clear_t.size() / 4, clear_t.end());
    const double t_clear = clear_t[clear_t.size() / 4];
    std::nth_element(clear_s.begin(), clear_s.begin() + clear_s.size() / 2, clear_s.end());
    std::nth_element(clear_v.begin(), clear_v.begin() + clear_v.size() / 2, clear_v.end());
    const float pale = 0.8f * clear_s[clear_s.size() / 2], shaded = 0.85f * clear_v[clear_v.size() / 2];
    st.clear_texture = t_clear;
    st.texture_applied = true;

    // Textured clear pixels, paler or darker than the clear sky -> cloud.
    const double rough = std::max(s.texture_factor * t_clear, t_clear + 1.5);
    std::vector<std::int64_t> row_to(static_cast<std::size_t>(h), 0);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* m = sky_mask.row(y);
            const float* t = tex.row(y);
            float* c = cloud_binary.row(y);
            for (int x = 0; x < w; ++x) {
                if (m[x] < 0.5f || c[x] > 0.5f || t[x] <= rough) continue;
                float sat, val;
                sat_val(x, y, sat, val);
                if (sat >= pale && val >= shaded) continue;  // the clear sky's own colour
                c[x] = 1.0f;
                ++row_to[std::size_t(y)];
            }
        }
    });
    for (std::int64_t n : row_to) st.to_cloud_px += n;
    st.cloud_fraction = double(sky - clear + st.to_cloud_px) / double(sky);
}

}  // namespace sunshift::analysis
