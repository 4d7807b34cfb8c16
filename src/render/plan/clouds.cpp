// The cloud part of the plan (plan.h, RelightPlan::Data "Clouds"): what the clouds pass
// (passes/clouds.cpp) needs of the photo, made once: the sampling noise, the light samples'
// coverage of the photo's clouds, the painted coverage of mode add, and the clear sky under
// the photo's clouds for the modes that take them out.
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include <sunshift/clouds/noise.h>
#include <sunshift/core/parallel.h>

#include "imaging/filters.h"
#include "imaging/pyramid.h"
#include "render/plan/plan.h"

namespace sunshift::render {
namespace {

constexpr int kSmall = RelightPlan::Data::kSmallFactor;
using imaging::parallel_ranges;

// k x k means of a 1-channel map (the last block clipped).
ImageF block_means(const ImageF& m, int k, const ExecContext& ctx) {
    const int w = m.width(), h = m.height(), qw = (w + k - 1) / k, qh = (h + k - 1) / k;
    ImageF out = ImageF::uninitialized(qw, qh, 1);
    parallel_ranges(qh, ctx, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < qw; ++i) {
                double sum = 0, n = 0;
                for (int y = j * k; y < std::min(h, (j + 1) * k); ++y)
                    for (int x = i * k; x < std::min(w, (i + 1) * k); ++x) {
                        sum += m.at(x, y, 0);
                        n += 1;
                    }
                out.at(i, j, 0) = float(sum / n);
            }
    });
    return out;
}

// The clear-sky fill (plan.h clear_fill): the ratio photo / cr0 over clear sky pixels
// (cloud mask under 0.1),
// pushed under the clouds and the foreground, times cr0.
ImageF clear_sky_fill(const RelightPlan::Data& p, const ExecContext& ctx) {
    const analysis::Scene& sc = *p.scene;
    const ImageF& photo = *p.photo;
    const int w = p.w, h = p.h, sw = p.cr0.width(), sh = p.cr0.height();
    ImageF ratio = ImageF::uninitialized(sw, sh, 3), hole = ImageF::uninitialized(sw, sh, 1);
    parallel_ranges(sh, ctx, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < sw; ++i) {
                double sum[3] = {0, 0, 0}, k = 0, n = 0;
                for (int y = j * kSmall; y < std::min(h, (j + 1) * kSmall); ++y)
                    for (int x = i * kSmall; x < std::min(w, (i + 1) * kSmall); ++x) {
                        const double cloud = sc.cloud_mask.empty() ? 0.0 : sc.cloud_mask.at(x, y, 0);
                        const double sun = sc.sun_mask.empty() ? 0.0 : sc.sun_mask.at(x, y, 0);
                        // Clear sky only: no cloud (a soft mask's edge of 0.1 is already half
                        // cloud-white: the weight falls to 0 there), no sun disc (its glare
                        // is not sky colour).
                        const double clear = std::max(0.0, 1.0 - cloud / 0.1);
                        const double wk = sc.sky_alpha.at(x, y, 0) * clear * clear * (1.0 - sun);
                        for (int c = 0; c < 3; ++c) sum[c] += wk * photo.at(x, y, c);
                        k += wk;
                        n += 1;
                    }
                for (int c = 0; c < 3; ++c) {
                    const double r0 = std::max(1e-6, double(p.cr0.at(i, j, c)));
                    ratio.at(i, j, c) = k > 1e-9 ? float(sum[c] / k / r0) : 0.0f;
                }
                // Trust a block in proportion to its clear share (fully from half of it).
                hole.at(i, j, 0) = float(std::clamp(1.0 - 2.0 * k / n, 0.0, 1.0));
            }
    });
    ImageF fill = imaging::push_pull_fill(ratio, hole, ctx);
    for (int j = 0; j < sh; ++j)
        for (int i = 0; i < sw; ++i)
            for (int c = 0; c < 3; ++c) fill.at(i, j, c) *= p.cr0.at(i, j, c);
    return fill;
}

// The photo shows its clouds' outline, not their depth; a cloud is thin near its outline
// and thick inside. Light coverage falls toward the outline: x (0.2 + 0.8 smoothstep(0, D, d)),
// d the distance (map pixels) to the nearest clear pixel (cover < 0.5), D 3 % of the map's
// height. Without it the volume filled the outline as a uniform slab, and a cumulus top with
// a low sun in front sat in the shadow of the cloud below it (a blue-grey rim where a thin
// backlit edge glows).
void thin_toward_edges(ImageF& cover) {
    const int w = cover.width(), h = cover.height();
    cv::Mat cloud(h, w, CV_8U);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) cloud.at<std::uint8_t>(y, x) = cover.at(x, y, 0) >= 0.5f ? 255 : 0;
    cv::Mat dist;
    cv::distanceTransform(cloud, dist, cv::DIST_L2, 3);
    const float inv_d = 1.0f / std::max(1.0f, 0.03f * float(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float t = std::min(1.0f, dist.at<float>(y, x) * inv_d);
            cover.at(x, y, 0) *= 0.2f + 0.8f * t * t * (3.0f - 2.0f * t);
        }
}

}  // namespace

Status plan_clouds(RelightPlan::Data& p, const RelightSettings& s, const CloudResources* res, const ExecContext& ctx,
                   StageTimings* timings) {
    p.clouds_mode = s.clouds.mode;
    if (p.clouds_mode == "off") return Status::ok();
    const analysis::Scene& sc = *p.scene;
    {
        ScopedTimer tm(timings, "Plan: cloud noise");
        if (res && res->noise) {
            p.cloud_noise = res->noise;
        } else {
            clouds::NoiseTextures t;
            SUNSHIFT_RETURN_IF_ERROR(clouds::generate_noise(t, clouds::NoiseSettings{}, ctx));
            p.cloud_noise = std::make_shared<const clouds::CloudNoise>(t, ctx);
        }
    }
    if (p.clouds_mode == "keep" || p.clouds_mode == "add") {
        p.slab_noise = std::make_shared<const clouds::CloudNoise>(clouds::structureless_noise(), ctx);
    }
    ScopedTimer tm(timings, "Plan: cloud coverage");
    // The light coverage maps have the same resolution at every quality scale (blocks of
    // 4 / scale frame pixels: 4 photo pixels): at a quarter-scale preview, 4 x 4 blocks of
    // its pixels blurred the photo's cloud shadows and brightened the clouds near the sun.
    const int block = std::max(1, kSmall / p.scale);
    if (!sc.cloud_mask.empty()) {
        // Light coverage: the mask's block means where the block is sky, the cover below.
        // Over the photo's sun (where the analysis cleared the mask) the cover around it as
        // well (the split is filled in there): a clear hole in the light cover let the new
        // sun light the cloud inside the old sun's disc unshaded, 2-3 times the photo's white
        // in the hazy city square, a bright crescent once relit.
        ImageF cover = block_means(sc.cloud_mask, block, ctx);
        const ImageF alpha = block_means(sc.sky_alpha, block, ctx);
        const ImageF sun = sc.sun_mask.empty() ? ImageF() : block_means(sc.sun_mask, block, ctx);
        if (!p.cloud_split.empty())
            for (int j = 0; j < cover.height(); ++j)
                for (int i = 0; i < cover.width(); ++i) {
                    const float a = alpha.at(i, j, 0);
                    const int ci = std::min(p.cloud_split.width() - 1, i * block / kSmall);
                    const int cj = std::min(p.cloud_split.height() - 1, j * block / kSmall);
                    const float split = p.cloud_split.at(ci, cj, 0);
                    float c = a * std::min(1.0f, cover.at(i, j, 0) / std::max(a, 1e-3f)) + (1.0f - a) * split;
                    if (!sun.empty()) c += sun.at(i, j, 0) * (std::max(c, split) - c);
                    cover.at(i, j, 0) = c;
                }
        thin_toward_edges(cover);
        p.cloud_light_cover = std::move(cover);
    }
    if (p.clouds_mode == "add" && res && !res->mask.empty()) {
        const ImageF& m = res->mask;
        if (m.channels() != 1) return Status::bad_input("--cloud-mask: the coverage mask must have one channel");
        if (m.width() != p.w * p.scale || m.height() != p.h * p.scale)
            return Status::bad_input("--cloud-mask is " + std::to_string(m.width()) + "x" + std::to_string(m.height()) +
                                     ", the photo " + std::to_string(p.w * p.scale) + "x" + std::to_string(p.h * p.scale));
        p.added_mask = p.scale > 1 ? imaging::downsample(m, p.scale, ctx) : m;
        for (float& v : p.added_mask.data()) v = std::clamp(v, 0.0f, 1.0f);
        p.added_light_cover = block_means(p.added_mask, block, ctx);
    }
    if (p.has_sky && (p.clouds_mode == "remove" || p.clouds_mode == "procedural" || p.clouds_mode == "paper"))
        p.clear_fill = clear_sky_fill(p, ctx);
    return Status::ok();
}

}  // namespace sunshift::render
