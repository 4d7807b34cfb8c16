// relight(): frame assembly for a new sun (see include/sunshift/render/relight.h).
//
// Units. The atmosphere renders absolute radiance; the photo is display-referred linear
// light of unknown exposure. The rendered skies are brought to the photo's units by one
// factor e = mean photo sky luminance / mean rendered sky luminance at the ORIGINAL sun, so
// brightness changes between the original and the new sun carry through.
//
// Sky (6.1, with one change). f is Reinhard's lαβ transfer taking the rendered sky at the
// original sun onto the photo sky's statistics. The paper's sky is P = t Cr + (1 - t) f(Cr)
// (Cr rendered for the new sun). To keep the photo's own sky (its clouds, texture, camera
// colour) where the sun has not moved far, we blend with the photo's sky relit by the ratio
// of the transferred renders, Cs f(Cr_new) / f(Cr_orig):
//     C's = (1 - t) Cs f(Cr_new) / f(Cr_orig) + t P,   t = 1 - exp(-(angle / scale)^2),
// so t = 0 (sun unmoved) returns the photo's sky exactly and t -> 1 the paper's. Cloud
// pixels keep the relit photo clouds whatever t (no cloud renderer yet); the split uses the
// cloud cover around each pixel, the soft cloud mask blurred by 2 % of the frame height and
// normalised by the sky alpha's blur, at 1/4 size (cloud_cover, plan.cpp).
// The photo's sun and its glare are a layer G (plan.cpp): once the sun has moved (over 1
// degree) they are taken out of the photo's sky and added back around the new sun after the
// blend, with the new sun disc (rendered, limb-darkened, behind clouds); the glare goes on
// the tone-mapped frame as a screen layer (the profile's luminance in the new disc's colour,
// white where the photo clipped), sized by the new disc's brightness.
//
// Foreground (6.2). Q = mean(Cf) / mean(Cs), mean(C'f) = Q mean(C's), C'f = Cf mean(C'f) /
// mean(Cf) (eq. 13): a per-channel gain mean(C's) / mean(Cs), whose luminance we replace by
// the ratio of the horizontal sun + sky illuminance (new / original sun), which falls
// monotonically as the sun sets, keeping eq. 13's colour (--foreground-gain sky); the light
// falls on surfaces spread over the upper hemisphere by default (--foreground-normals, see
// plan.cpp), not on a horizontal plane that a setting sun no longer lights. By default
// (irradiance) the colour comes from the irradiance ratio per channel as well: eq. 13's
// colour follows the VISIBLE sky, which turns white toward the sun and blue away from it,
// so a sideways move of the sun recoloured the ground by up to 6 % on the shared photos.
// Hunt effect (eq. 14): C''f = (C'f / L'f)^s L'f with s = (illuminance on the foreground,
// new / original, at most 1)^(1/4), the illuminance being the visible sun's AND the sky's
// (--hunt-light total, the default: a hidden sun leaves the skylight, and the Hunt effect
// follows the adapting luminance), or the paper's "normalised cosine-weighted power of the
// visible sun" (--hunt-light sun: visible fraction ratio x direct illuminance ratio^(1/4),
// which greys the scene completely whenever the sun is hidden). The 4th root because the
// plain ratio already greys a golden-hour scene (sun at 10 degrees: ratio 0.2), which real
// golden hours are not.
//
// Blend (6.3): Laplacian pyramids of C's and C''f (4 levels, pyramid.h), weighted by the
// soft sky alpha's Gaussian pyramid, in the compressed domain x / (1 + x) (an HDR sky would
// leak into the ground). Optional aerial perspective on the foreground (see the layers pass).
// Tone mapping: Reinhard 2002 with key scale k = (log-average of the photo / of the
// frame)^adaptation (a camera partly re-exposing; 1 is Reinhard's own normalisation) and
// white point max(1, k x 99.9th percentile luminance off the sun disc): white 1 and k 1 are
// the identity on [0, 1], so an unmoved sun gives back the input.
//
// Cost. Everything that depends on the photo and not on the new sun is in the RelightPlan
// (plan.cpp). A frame renders the sky for the new sun at 1/2 and at 1/4 size (one shared
// sky-view table), applies f on the coarse grid, then makes the sky (glare taken out) and
// foreground layers, compresses them and forms the blend's difference image in ONE pass, builds that image's pyramid, collapses it (EXPAND
// inline), and decompresses, adds the disc and the glare, exposes and gathers the tone-map
// statistics in one more.
#include <sunshift/render/relight.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <glm/geometric.hpp>

#include <sunshift/atmosphere/render.h>
#include <sunshift/core/color.h>
#include <sunshift/core/fast_math.h>
#include <sunshift/core/parallel.h>

#include "analysis/filters.h"
#include "render/plan.h"
#include "render/pyramid.h"

namespace sunshift::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using analysis::detail::parallel_ranges;

double luminance_of(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// Tone-map statistics of one reduction tile: a 1024-bin histogram of log10 luminance over
// [1e-4, 1e4] (1.8 % a bin) off the sun disc, and the log-average's sum.
struct ToneStats {
    static constexpr int kBins = 1024;
    std::array<std::uint32_t, kBins> hist{};
    double n = 0, log_sum = 0, samples = 0;
};

// Hunt effect (eq. 14) on one colour plane of a row: C'' = (C' / L')^s L' where L' > 0.
// Branch-free with restrict pointers, one power per iteration, so it vectorises (GCC 12
// gives up on if-converting three powers in one loop body).
void hunt_plane(float* __restrict c, const float* __restrict lum, int n, float s) {
    for (int x = 0; x < n; ++x) {
        const float l = lum[x];
        const bool lit = l > 0.0f;
        const float v = fast_pow(std::max(c[x] / (lit ? l : 1.0f), 0.0f), s) * l;
        c[x] = lit ? v : c[x];
    }
}

}  // namespace

Status validate(const RelightSettings& s) {
    if (!(s.sun_size > 0 && s.sun_size <= 50)) return Status::invalid_argument("--sun-size must be in (0, 50]");
    if (!(s.transfer_scale_deg > 0 && s.transfer_scale_deg <= 180))
        return Status::invalid_argument("--transfer-scale must be in (0, 180] degrees");
    if (!(s.altitude_m >= 0 && s.altitude_m <= 1e5)) return Status::invalid_argument("altitude must be in [0, 1e5] m");
    if (s.placement == SunPlacement::angles && !(s.elevation_deg >= -90 && s.elevation_deg <= 90))
        return Status::invalid_argument("--sun-elevation must be in [-90, 90]");
    if (s.foreground_gain != "irradiance" && s.foreground_gain != "sky")
        return Status::invalid_argument("--foreground-gain must be irradiance or sky");
    if (s.transfer_shift != "full" && s.transfer_shift != "scaled")
        return Status::invalid_argument("--transfer-shift must be full or scaled");
    if (s.hunt_light != "total" && s.hunt_light != "sun")
        return Status::invalid_argument("hunt_light must be total or sun");
    if (s.foreground_normals != "hemisphere" && s.foreground_normals != "up")
        return Status::invalid_argument("--foreground-normals must be hemisphere or up");
    if (!(s.adaptation >= 0.0 && s.adaptation <= 1.0)) return Status::invalid_argument("--adaptation must be in [0, 1]");
    if (s.tonemap != "reinhard" && s.tonemap != "reinhard-local" && s.tonemap != "none")
        return Status::invalid_argument("--tonemap must be reinhard, reinhard-local or none");
    if (!std::isfinite(s.exposure_ev) || std::fabs(s.exposure_ev) > 30)
        return Status::invalid_argument("--exposure must be within +-30 EV");
    if (!std::isfinite(s.sun_x) || !std::isfinite(s.sun_y)) return Status::invalid_argument("--sun-to must be finite");
    return Status::ok();
}

Status relight(const ImageF& photo, const analysis::Scene& sc, const atmosphere::Sky& sky,
               const RelightSettings& s, const ExecContext& ctx, Frame& frame, StageTimings* timings) {
    RelightPlan plan;
    SUNSHIFT_RETURN_IF_ERROR(make_plan(photo, sc, sky, s, ctx, plan, timings));
    return relight(plan, s, ctx, frame, timings);
}

Status relight(const RelightPlan& plan, const RelightSettings& s, const ExecContext& ctx, Frame& frame,
               StageTimings* timings) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    if (plan.empty()) return Status::invalid_argument("relight: empty plan");
    const RelightPlan::Data& p = plan.data();
    if (s.altitude_m != p.altitude_m || s.sun_size != p.sun_size || s.default_elevation_deg != p.default_elevation_deg ||
        s.default_azimuth_deg != p.default_azimuth_deg || s.guess_original_sun != p.guess_original_sun ||
        s.aerial_perspective != p.aerial_requested ||
        (s.foreground_normals == "hemisphere") != p.hemisphere_normals)
        return Status::invalid_argument(
            "relight: altitude, sun size, default sun, aerial perspective or foreground normals differ from the "
            "plan's; make a new plan");
    const ImageF& photo = *p.photo;
    const analysis::Scene& sc = *p.scene;
    const atmosphere::Sky& sky = *p.sky;
    const int w = p.w, h = p.h;
    const PinholeCamera& cam = p.camera;
    // Start afresh, keeping the previous frame's memory.
    FrameBuffers buf = std::move(frame.buffers);
    if (buf.collapse.empty()) buf.collapse.resize(1);
    buf.collapse[0] = std::move(frame.hdr);
    ImageF image = std::move(frame.image);
    frame = Frame{};

    // The new sun.
    double el1 = p.el0, az1 = p.az0;
    switch (s.placement) {
        case SunPlacement::original: break;
        case SunPlacement::pixel: az_el(cam.direction(s.sun_x, s.sun_y), az1, el1); break;
        case SunPlacement::angles: el1 = s.elevation_deg; az1 = s.azimuth_deg; break;
        case SunPlacement::delta: el1 = std::clamp(p.el0 + s.elevation_deg, -90.0, 90.0); az1 = p.az0 + s.azimuth_deg; break;
    }
    const glm::dvec3 sun1 = direction_from_az_el(az1, el1);
    const double angle = std::acos(std::clamp(glm::dot(p.sun0, sun1), -1.0, 1.0)) / kDeg;
    const double t = s.transfer ? 1.0 - std::exp(-std::pow(angle / s.transfer_scale_deg, 2.0)) : 1.0;
    const double moved = std::clamp(angle / 1.0, 0.0, 1.0);  // 0 unmoved .. 1 beyond 1 degree
    frame.transfer_t = t;
    frame.sun_elevation_deg = el1;
    frame.original_elevation_deg = p.el0;
    frame.original_azimuth_deg = p.az0;
    frame.original_sun = p.original_sun;
    frame.sun_azimuth_deg = az1;

    // The sky for the new sun through the photo's camera, in photo units: at 1/2 size for the
    // frame, bilinear in between, and at 1/4 size as the original one in the plan (so an
    // unmoved sun gives a transfer ratio of exactly 1), both from one sky-view table. The
    // half size loses almost nothing: each pixel of a render is itself a bilinear lookup in
    // that 128 x 128 table (about 1.4 degrees a cell in azimuth; a frame pixel is 0.05-0.1
    // degree). What it does soften is the render's hard edge at the geometric horizon (sky
    // above, ground below), over one full-size pixel; the photo's own horizon covers it.
    constexpr int kSmall = RelightPlan::Data::kSmallFactor;
    ImageF& cr1 = buf.sky_half;
    ImageF& cr1_small = buf.sky_small;
    {
        ScopedTimer tm(timings, "Sky (new sun)");
        atmosphere::SkyRenderSettings rs;
        rs.width = (w + 1) / 2;
        rs.height = (h + 1) / 2;
        rs.projection = atmosphere::Projection::pinhole;
        rs.camera = p.camera_settings;
        rs.altitude_m = s.altitude_m;
        rs.sun_disk = false;
        rs.sun_elevation_deg = el1;
        rs.sun_azimuth_deg = az1;
        const atmosphere::SkyViewTable table(sky, p.camera_pos, sun1, 128, 128, ctx);
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr1, sky, rs, ctx, &table));
        atmosphere::SkyRenderSettings rs_small = rs;
        rs_small.width = (w + kSmall - 1) / kSmall;
        rs_small.height = (h + kSmall - 1) / kSmall;
        SUNSHIFT_RETURN_IF_ERROR(atmosphere::render_sky(cr1_small, sky, rs_small, ctx, &table));
        const float e = float(p.exposure);
        for (float& v : cr1.data()) v *= e;
        for (float& v : cr1_small.data()) v *= e;
    }
    const ExpandTaps half_x(w, cr1.width()), half_y(h, cr1.height());
    CoarseGrid f1;
    {
        ScopedTimer tm(timings, "Colour transfer grid");
        // f maps the render at the original sun onto the photo's sky statistics, scaling
        // deviations from the render's mean mu0 by k = sd_photo / sd_render (per lαβ
        // channel). The new render's own mean mu1 differs from mu0 by the sun's change; f
        // as it is scales that change by k as well, so a photo whose sky is nearly uniform
        // (k << 1: a dark dawn, an overcast) hardly brightens or reddens. "full" keeps k for
        // the deviations and passes the change of mean through:
        //     f1(x) = (x - mu1) k + mu_photo + (mu1 - mu0),
        // which is f itself at the original sun (mu1 = mu0).
        LabTransfer f = p.transfer;
        if (s.transfer_shift == "full" && angle >= 1e-9) {
            double mu1[3], sd1[3];
            lab_statistics(cr1_small, p.alpha_small, ctx, mu1, sd1);
            f = p.transfer.shifted(mu1);
        }
        f1 = transfer_grid(cr1_small, f, w, h, ctx);
    }
    if (f1.gw != p.f0.gw || f1.gh != p.f0.gh) return Status::internal("relight: transfer grids differ in size");
    const double vis1 = angle < 1e-9 ? p.vis0 : disc_visibility(p, sun1, el1);
    frame.sun_visible = vis1;

    // The new sun disc (limb-darkened, size scale, behind clouds), in photo units, on its
    // bounding box; not drawn when its centre is off-frame by more than its radius.
    MapCrop sun_disc;
    {
        ScopedTimer tm(timings, "Sun disc");
        double px = 0, py = 0;
        if (cam.project(sun1, px, py)) {
            const double rad = p.disc_radius_px + 2.0;
            const int bx0 = std::max(0, int(px - rad)), bx1 = std::min(w, int(px + rad) + 1);
            const int by0 = std::max(0, int(py - rad)), by1 = std::min(h, int(py + rad) + 1);
            if (bx1 > bx0 && by1 > by0) {
                sun_disc.x0 = bx0;
                sun_disc.y0 = by0;
                sun_disc.values = ImageF(bx1 - bx0, by1 - by0, 3, 0.0f);
                for (int y = by0; y < by1; ++y)
                    for (int x = bx0; x < bx1; ++x) {
                        const glm::dvec3 v = cam.direction(x + 0.5, y + 0.5);
                        if (glm::dot(v, sun1) < p.cos_disc) continue;
                        const atmosphere::Rgb l = sky.sun_radiance(p.camera_pos, v, sun1, s.sun_size);
                        const double k = p.exposure * (1.0 - (sc.cloud_mask.empty() ? 0.0 : sc.cloud_mask.at(x, y, 0)));
                        float* o = sun_disc.values.pixel(x - bx0, y - by0);
                        o[0] = float(k * l.x);
                        o[1] = float(k * l.y);
                        o[2] = float(k * l.z);
                    }
            }
        }
    }

    // Sky layer, one pixel (see the file comment), c the soft cloud mask:
    //     C's = c Cs R + (1 - c) ((1 - t) Cs R + t (t Cr1 + (1 - t) f1)),  R = f1 / f0,
    //         = Cs R (c + (1 - c)(1 - t)) + (1 - c) t (t Cr1 + P),      P = (1 - t) f1.
    // R and P live on the coarse grid (6 channels, one bilinear fetch a pixel); Cr1 comes
    // from the half-size render.
    const float tf = float(t);
    const int gw = f1.gw, gh = f1.gh;
    CoarseGrid rp;
    rp.shift = f1.shift;
    rp.step = f1.step;
    rp.gw = gw;
    rp.gh = gh;
    rp.values = ImageF::uninitialized(gw, gh, 6);
    {
        ScopedTimer tm(timings, "Colour transfer grid");
        for (int j = 0; j < gh; ++j)
            for (int i = 0; i < gw; ++i) {
                const float* a0 = p.f0.values.pixel(i, j);
                const float* a1 = f1.values.pixel(i, j);
                float* o = rp.values.pixel(i, j);
                for (int c = 0; c < 3; ++c) {
                    o[c] = (a1[c] + 1e-4f) / (a0[c] + 1e-4f);
                    o[3 + c] = (1.0f - tf) * a1[c];
                }
            }
    }
    const ImageF* cloud_map = p.cloud_split.empty() ? nullptr : &p.cloud_split;
    // Near the photo's sun "clouds" are mostly its halo: once the sun has moved their weight
    // drops by the plan's halo part of the cover (m x cover x exp(-(d / 4 r)^2)).
    const float mf = float(moved);
    const bool halo_clear = cloud_map && p.has_cloud_halo && moved > 0.0;
    // The 1/4-size maps (cloud cover, foreground fill): bilinear taps per column and row.
    const int qw = (w + kSmall - 1) / kSmall, qh = (h + kSmall - 1) / kSmall;
    const ExpandTaps quarter_x(w, qw, kSmall), quarter_y(h, qh, kSmall);
    // Per row: the grid and the half-size sky interpolated vertically once (`gv`, 6 gw floats;
    // `hv`, 3 x half width, then the cover's 2 x quarter width), then each pixel
    // interpolates horizontally.
    const int hw = cr1.width();
    const auto prepare_row = [&](int y, float* gv, float* hv) {
        const int j = y >> rp.shift;
        const float ty = float(y & (rp.step - 1)) / float(rp.step);
        const float* ga = rp.values.row(j);
        const float* gb = rp.values.row(j + 1);
        for (int i = 0; i < 6 * gw; ++i) gv[i] = ga[i] + ty * (gb[i] - ga[i]);
        const float* c0 = cr1.row(half_y.i0[std::size_t(y)]);
        const float* c1 = cr1.row(half_y.i1[std::size_t(y)]);
        const float hy = half_y.t[std::size_t(y)];
        for (int i = 0; i < 3 * hw; ++i) hv[i] = c0[i] + hy * (c1[i] - c0[i]);
        if (cloud_map) {
            const float* q0 = cloud_map->row(quarter_y.i0[std::size_t(y)]);
            const float* q1 = cloud_map->row(quarter_y.i1[std::size_t(y)]);
            const float qy = quarter_y.t[std::size_t(y)];
            float* cv = hv + 3 * hw;
            for (int i = 0; i < 2 * qw; ++i) cv[i] = q0[i] + qy * (q1[i] - q0[i]);
        }
    };
    const auto sky_pixel = [&](int x, const float* gv, const float* hv, const float* cs_px, float o[3]) {
        const int i = x >> rp.shift;
        const float tx = float(x & (rp.step - 1)) / float(rp.step);
        const float* g0 = gv + 6 * i;
        const float* g1 = g0 + 6;
        const float* h0 = hv + 3 * half_x.i0[std::size_t(x)];
        const float* h1 = hv + 3 * half_x.i1[std::size_t(x)];
        const float hx = half_x.t[std::size_t(x)];
        float cloud = 0.0f;
        if (cloud_map) {
            const float* q0 = hv + 3 * hw + 2 * quarter_x.i0[std::size_t(x)];
            const float* q1 = hv + 3 * hw + 2 * quarter_x.i1[std::size_t(x)];
            const float qx = quarter_x.t[std::size_t(x)];
            cloud = q0[0] + qx * (q1[0] - q0[0]);
            if (halo_clear) cloud -= mf * (q0[1] + qx * (q1[1] - q0[1]));
        }
        const float mix = (1.0f - cloud) * tf, keep = 1.0f - mix;  // c + (1 - c)(1 - t) = 1 - (1 - c) t
        for (int c = 0; c < 3; ++c) {
            const float ratio = g0[c] + tx * (g1[c] - g0[c]);
            const float paper = g0[3 + c] + tx * (g1[3 + c] - g0[3 + c]);
            const float r1 = h0[c] + hx * (h1[c] - h0[c]);
            o[c] = cs_px[c] * ratio * keep + mix * (tf * r1 + paper);
        }
    };

    // The photo's sun and glare (plan.cpp), once the sun has moved (m = 1 beyond 1 degree):
    // removed from the photo's sky, Cs - m G, and added back after the blend around the new
    // sun (shifted by the sun's move on the image), in the new sun's colour, dimmed as its
    // luminance falls (never brightened: the photo's glare is clipped), and by its
    // visibility. An unmoved sun leaves the photo as it is.
    const MapCrop& glare = p.glare;
    const bool remove_glare = !glare.values.empty() && moved > 0.0;
    // The final sky of row y, pixels [x0, x1), into `out` (indexed by x, 3 w floats); gv, hv:
    // scratch of prepare_row's sizes.
    const auto sky_row = [&](int y, int x0, int x1, float* gv, float* hv, float* out) {
        prepare_row(y, gv, hv);
        for (int x = x0; x < x1; ++x) {
            if (remove_glare && glare.contains(x, y)) {
                const float* ph = photo.pixel(x, y);
                const float* g = glare.values.pixel(x - glare.x0, y - glare.y0);
                const float cs[3] = {ph[0] - mf * g[0], ph[1] - mf * g[1], ph[2] - mf * g[2]};
                sky_pixel(x, gv, hv, cs, out + 3 * x);
            } else {
                sky_pixel(x, gv, hv, photo.pixel(x, y), out + 3 * x);
            }
        }
    };
    const std::size_t gv_size = std::size_t(6 * gw), hv_size = std::size_t(3 * hw + 2 * qw);

    // Foreground gain (eq. 13, replaced in luminance, see the file comment) and Hunt's s.
    std::array<double, 3> gain{1.0, 1.0, 1.0};
    {
        ScopedTimer tm(timings, "Foreground gain");
        const glm::dvec3 e0 = p.irradiance0, e1 = ground_irradiance(p, sun1, vis1);
        const double y_ratio = luminance_of(e0) > 0 ? luminance_of(e1) / luminance_of(e0) : 1.0;
        if (s.foreground_gain == "irradiance") {
            // Colour from the irradiance too: independent of where the camera looks.
            for (int c = 0; c < 3; ++c) gain[std::size_t(c)] = e0[c] > 0 ? e1[c] / e0[c] : y_ratio;
        } else {
            // Eq. 13's colour: mean new sky / mean photo sky (the disc left out: it would
            // dominate the mean); a sky-less photo takes the renders' means.
            std::array<double, 4> m0{}, m1{};
            if (p.has_sky) {
                const ImageF& alpha = sc.sky_alpha;
                m0 = p.photo_sky;
                m1 = deterministic_reduce(
                    photo.roi(), ctx, std::array<double, 4>{},
                    [&](const Roi& r) {
                        std::array<double, 4> q{};
                        std::vector<float> gv(gv_size), hv(hv_size), row(std::size_t(3 * w));
                        for (int y = r.y0; y < r.y1; ++y) {
                            sky_row(y, r.x0, r.x1, gv.data(), hv.data(), row.data());
                            for (int x = r.x0; x < r.x1; ++x) {
                                const double a = alpha.at(x, y, 0);
                                if (a <= 0.0) continue;
                                for (int c = 0; c < 3; ++c) q[std::size_t(c)] += a * row[std::size_t(3 * x + c)];
                            }
                        }
                        return q;
                    },
                    [](std::array<double, 4> a, const std::array<double, 4>& b) {
                        for (std::size_t i = 0; i < 4; ++i) a[i] += b[i];
                        return a;
                    });
            } else {
                m0 = weighted_mean_rgb(p.cr0, ImageF(), ctx);
                m1 = weighted_mean_rgb(cr1_small, ImageF(), ctx);
            }
            for (int c = 0; c < 3; ++c)
                gain[std::size_t(c)] = m0[std::size_t(c)] > 0 ? m1[std::size_t(c)] / m0[std::size_t(c)] : 1.0;
            const double gy = 0.2126 * gain[0] + 0.7152 * gain[1] + 0.0722 * gain[2];
            for (double& g : gain) g = gy > 0 ? g / gy * y_ratio : y_ratio;
        }
    }
    // The new sun's visible fraction relative to the original's (also dims the moved glare).
    const double vis_ratio = p.vis0 > 0 ? std::clamp(vis1 / p.vis0, 0.0, 1.0) : (vis1 > 0 ? 1.0 : 0.0);
    double hs = 1.0;
    if (s.hunt && s.hunt_light == "sun") {
        // The paper's s: (visibility ratio) x (direct illuminance ratio)^(1/4): an occluded
        // or set sun greys the scene; a low but visible one (golden hour) only a little.
        const double p1 = vis1 * direct_illuminance(p, sun1);
        const double e_ratio =
            p.sun_power0 > 0 ? std::clamp((p1 / std::max(vis1, 1e-12)) / (p.sun_power0 / p.vis0), 0.0, 1.0) : 1.0;
        hs = vis1 > 0 ? vis_ratio * std::pow(e_ratio, 0.25) : 0.0;
    } else if (s.hunt) {
        // The eye adapts to all the light (Hunt 1952: colourfulness falls with the adapting
        // luminance), sun and sky: s = (E1 / E0)^(1/4) at most 1, E the foreground's
        // illuminance (visible direct + sky) for the new and the original sun. A sun behind a
        // cloud or a ridge leaves the skylight (s ~ 0.6-0.7 at noon), twilight greys the
        // scene gradually (s ~ 0.2-0.3 with the sun at -5 degrees), and never to grey.
        const double e0 = luminance_of(p.irradiance0), e1 = luminance_of(ground_irradiance(p, sun1, vis1));
        hs = e0 > 0 ? std::pow(std::clamp(e1 / e0, 0.0, 1.0), 0.25) : 1.0;
    }
    frame.hunt_s = hs;

    // Aerial perspective: the in-scatter at the new sun on the same grid as the plan's.
    AerialGrid aerial1;
    if (p.aerial_perspective) {
        ScopedTimer tm(timings, "Aerial perspective");
        aerial1 = aerial_grid(p, sun1, ctx);
    }
    const bool aerial = p.aerial_perspective;

    // Sky and foreground layers, compressed c = x / (1 + x) and differenced for the blend in
    // one pass: b = c(fg), d = c(sky) - c(fg). The compressed domain keeps a sky tens of times
    // brighter than the ground (near a low sun) from leaking into the foreground as a bright
    // fog around every skyline through the pyramid's bands.
    ImageF& b = buf.layer_b;
    if (buf.pyramid.empty()) buf.pyramid.resize(1);
    ImageF& d = buf.pyramid[0];
    ensure_size(b, w, h, 3);
    ensure_size(d, w, h, 3);
    ImageF sky_aov, fg_aov;
    if (s.keep_aovs) {
        sky_aov = ImageF::uninitialized(w, h, 3);
        fg_aov = ImageF::uninitialized(w, h, 3);
    }
    {
        ScopedTimer tm(timings, "Sky + foreground layers");
        const float g[3] = {float(gain[0]), float(gain[1]), float(gain[2])};
        const float hsf = float(hs);
        const bool hunt = hs < 1.0;
        // Under the foreground's soft edge the photo holds sky colours; a frame that changes
        // the foreground's light a lot relights the foreground's own colours there instead
        // (the plan's push-pull fill), by beta = |log2 of the luminance gain| / 2 in [0, 1]
        // (fully from a 4x change on): an unmoved sun (gain 1) relights the photo itself.
        const double gy = kLumR * gain[0] + kLumG * gain[1] + kLumB * gain[2];
        const float beta = p.foreground_fill.empty() || !(gy > 0)
                               ? 0.0f
                               : float(std::clamp(std::fabs(std::log2(gy)) / 2.0, 0.0, 1.0));
        frame.edge_fill = beta;
        const ImageF& fill = p.foreground_fill;
        // Row by row in stages: the per-pixel sky (bilinear fetches), the foreground, then
        // the compression as flat loops over 3w floats that the compiler vectorises.
        parallel_ranges(h, ctx, [&](int y0, int y1) {
            std::vector<float> sk(std::size_t(3 * w)), fg(std::size_t(3 * w)), planes(std::size_t(4 * w));
            std::vector<float> haze(aerial ? std::size_t(3 * w) : 0), gv(gv_size), hv(hv_size);
            std::vector<float> mixed(beta > 0.0f ? std::size_t(3 * w) : 0);
            float* pr = planes.data();
            float* pg = pr + w;
            float* pbl = pg + w;
            float* pl = pbl + w;
            for (int y = y0; y < y1; ++y) {
                const float* ph = photo.row(y);
                sky_row(y, 0, w, gv.data(), hv.data(), sk.data());
                if (beta > 0.0f) {
                    const float* fill0 = fill.row(quarter_y.i0[std::size_t(y)]);
                    const float* fill1 = fill.row(quarter_y.i1[std::size_t(y)]);
                    const float ty = quarter_y.t[std::size_t(y)];
                    const float* a = sc.sky_alpha.row(y);
                    for (int x = 0; x < w; ++x) {
                        const float k = beta * foreground_hole(a[x]);
                        float* o = mixed.data() + 3 * x;
                        if (k <= 0.0f) {
                            for (int c = 0; c < 3; ++c) o[c] = ph[3 * x + c];
                            continue;
                        }
                        const int i0 = 3 * quarter_x.i0[std::size_t(x)], i1 = 3 * quarter_x.i1[std::size_t(x)];
                        const float* a0 = fill0 + i0;
                        const float* a1 = fill0 + i1;
                        const float* b0 = fill1 + i0;
                        const float* b1 = fill1 + i1;
                        const float tx = quarter_x.t[std::size_t(x)];
                        for (int c = 0; c < 3; ++c) {
                            const float top = a0[c] + tx * (a1[c] - a0[c]), bot = b0[c] + tx * (b1[c] - b0[c]);
                            o[c] = ph[3 * x + c] + k * (top + ty * (bot - top) - ph[3 * x + c]);
                        }
                    }
                    ph = mixed.data();
                }
                // Foreground in planes (r, g, b rows) so the Hunt powers vectorise.
                if (aerial) {
                    // The photo's haze H = min(S0, 0.8 P) (the in-scatter at the original
                    // sun, at most 80 % of the pixel: depth and the model's clear air are
                    // estimates) comes off the surface, which is relit; H S1 / S0 (the same
                    // haze under the new sun) goes back after the Hunt effect. An unmoved
                    // sun gives P back.
                    const float* dep = sc.depth.row(y);
                    for (int x = 0; x < w; ++x) {
                        float h0[3], h1[3];
                        p.aerial0.sample(x, y, dep[x], h0);
                        aerial1.sample(x, y, dep[x], h1);
                        const float* q = ph + 3 * x;
                        float* plane[3] = {pr, pg, pbl};
                        for (int c = 0; c < 3; ++c) {
                            const float hz = std::min(h0[c], 0.8f * std::max(q[c], 0.0f));
                            plane[c][x] = (q[c] - hz) * g[c];
                            haze[std::size_t(3 * x + c)] = h0[c] > 1e-12f ? hz * (h1[c] / h0[c]) : 0.0f;
                        }
                    }
                } else {
                    for (int x = 0; x < w; ++x) {
                        pr[x] = ph[3 * x] * g[0];
                        pg[x] = ph[3 * x + 1] * g[1];
                        pbl[x] = ph[3 * x + 2] * g[2];
                    }
                }
                if (hunt) {
                    for (int x = 0; x < w; ++x)
                        pl[x] = float(kLumR) * pr[x] + float(kLumG) * pg[x] + float(kLumB) * pbl[x];
                    for (float* plane : {pr, pg, pbl}) hunt_plane(plane, pl, w, hsf);
                }
                for (int x = 0; x < w; ++x) {
                    fg[std::size_t(3 * x)] = pr[x];
                    fg[std::size_t(3 * x + 1)] = pg[x];
                    fg[std::size_t(3 * x + 2)] = pbl[x];
                }
                if (aerial)
                    for (int i = 0; i < 3 * w; ++i) fg[std::size_t(i)] += haze[std::size_t(i)];
                if (s.keep_aovs) {
                    std::copy(sk.begin(), sk.end(), sky_aov.row(y));
                    std::copy(fg.begin(), fg.end(), fg_aov.row(y));
                }
                float* pb = b.row(y);
                float* pd = d.row(y);
                const float* psk = sk.data();
                const float* pfg = fg.data();
                for (int i = 0; i < 3 * w; ++i) {
                    const float a = std::max(psk[i], 0.0f), f = std::max(pfg[i], 0.0f);
                    const float cf = f / (1.0f + f);
                    pb[i] = cf;
                    pd[i] = a / (1.0f + a) - cf;
                }
            }
        });
    }
    {
        ScopedTimer tm(timings, "Laplacian blend");
        gaussian_pyramid(buf.pyramid, int(p.alpha_pyramid.size()), buf.reduce_tmp, ctx);
        collapse_blend(buf.pyramid, p.alpha_pyramid, b, buf.collapse, ctx);
        frame.hdr = std::move(buf.collapse[0]);
    }

    // Decompress, add the disc, expose; gather the tone map's statistics on every other pixel
    // each way. The disc comes after the blend: its radiance is 10^5-10^6 times the sky's and
    // the pyramid's band-limited weights would ring around it; it is behind the foreground by
    // the sky alpha and behind clouds (in its layer), and only once the sun has moved (an
    // unmoved sun is the photo's own).
    // The photo's glare at the new sun: an integer shift of its layer and a per-channel scale.
    int gcx = 0, gcy = 0;
    float gscale[3] = {0, 0, 0}, gstretch = 1.0f;
    bool glare_moves = false;
    if (!glare.values.empty() && moved > 0.0) {
        double px1 = 0, py1 = 0;
        const glm::dvec3 l0 = p.sun_disc_radiance0, l1 = sky.sun_radiance(p.camera_pos, sun1, sun1, 1.0);
        if (cam.project(sun1, px1, py1) && luminance_of(l0) > 0) {
            gcx = int(std::lround(px1 - 0.5));
            gcy = int(std::lround(py1 - 0.5));
            // Colour: the new disc's own (its radiance over its luminance), on the profile's
            // luminance: the photo's halo also holds the colour of what it lit (golden cloud
            // rims drew a red disc around a noon sun). Size: the lens spreads the disc's light
            // as L PSF(d), and a power-law PSF ~ d^-4 (a lens's halo falls off steeply)
            // puts any given level, the clip included, at a radius ~ L^(1/4): the profile is
            // stretched by that (within [0.6, 1]) rather than dimmed, so a clipped sun stays
            // white at its core. Only the core is drawn, as a soft blob (a smooth fall from
            // 0.4 to 1.8 sun radii, the profile squared): the whole profile, flat-topped out to
            // 8 radii, read as a huge white disc (the photo's blob looks natural for its rays,
            // which a radial mean has not); the wide aureole is the rendered sky's own.
            const double raw = luminance_of(l1) / luminance_of(l0);
            for (int c = 0; c < 3; ++c) {
                const double colour = luminance_of(l1) > 0 ? l1[c] / luminance_of(l1) : 0.0;
                gscale[c] = float(moved * vis_ratio * colour);
            }
            gstretch = float(std::clamp(std::pow(std::max(raw, 1e-9), 1.0 / 4.0), 0.6, 1.0));
            glare_moves = gscale[0] > 0 || gscale[1] > 0 || gscale[2] > 0;
        }
    }
    const int gbins = int(p.glare_profile.size() / 3),
              gr = int(std::min(gstretch * p.glare_radius_px, 1.8 * gstretch * p.sun_radius_px)) + 1;
    const float g_in = float(0.4 * gstretch * p.sun_radius_px), g_out = float(1.8 * gstretch * p.sun_radius_px);
    std::vector<float> glare_lum(static_cast<std::size_t>(gbins));
    for (int i = 0; i < gbins; ++i) glare_lum[std::size_t(i)] = luminance(&p.glare_profile[std::size_t(i) * 3]);
    const float inv_bin = float(1.0 / (gstretch * p.glare_bin_px));

    ensure_size(image, w, h, 3);
    frame.image = std::move(image);
    ToneStats stats;
    {
        ScopedTimer tm(timings, "Tone map");
        const float expo = float(std::exp2(s.exposure_ev));
        const ImageF& alpha = sc.sky_alpha;
        const bool need_stats = s.tonemap != "none";
        stats = deterministic_reduce(
            frame.hdr.roi(), ctx, ToneStats{},
            [&](const Roi& r) {
                ToneStats q;
                for (int y = r.y0; y < r.y1; ++y) {
                    float* ph = frame.hdr.row(y);
                    float* pi = frame.image.row(y);
                    const bool sample_row = (y & 1) == 0;  // pixels with even x and y
                    for (int x = r.x0; x < r.x1; ++x) {
                        float* o = ph + 3 * x;
                        for (int c = 0; c < 3; ++c) {
                            const float v = std::clamp(o[c], 0.0f, 0.999999f);
                            o[c] = v / (1.0f - v);
                        }
                        bool on_disc = false;
                        if (sun_disc.contains(x, y)) {
                            const float* sp = sun_disc.values.pixel(x - sun_disc.x0, y - sun_disc.y0);
                            on_disc = sp[0] > 0.0f || sp[1] > 0.0f || sp[2] > 0.0f;
                            const float a = alpha.at(x, y, 0) * float(moved);
                            for (int c = 0; c < 3; ++c) o[c] += a * sp[c];
                        }
                        for (int c = 0; c < 3; ++c) {
                            o[c] *= expo;
                            pi[3 * x + c] = std::max(o[c], 0.0f);
                        }
                        if (!need_stats || !sample_row || (x & 1) != 0) continue;
                        const float l = luminance(pi + 3 * x);
                        q.log_sum += fast_log2(1e-4f + l);
                        q.samples += 1;
                        if (on_disc) continue;
                        // log10 = log2 x log10(2)
                        const float l10 = fast_log2(std::max(l, 1e-4f)) * 0.30103f;
                        const int bin = std::clamp(int((l10 + 4.0f) / 8.0f * (ToneStats::kBins - 1)), 0, ToneStats::kBins - 1);
                        q.hist[std::size_t(bin)] += 1;
                        q.n += 1;
                    }
                }
                return q;
            },
            [](ToneStats a, const ToneStats& q) {
                for (std::size_t i = 0; i < a.hist.size(); ++i) a.hist[i] += q.hist[i];
                a.n += q.n;
                a.log_sum += q.log_sum;
                a.samples += q.samples;
                return a;
            });
        if (need_stats) {
            // White point: the 99.9th percentile of luminance off the disc, at least 1.
            double cum = 0.0, white = 1.0;
            for (int bin = 0; bin < ToneStats::kBins; ++bin) {
                cum += stats.hist[std::size_t(bin)];
                if (cum >= 0.999 * stats.n) {
                    white = std::pow(10.0, (bin + 1) / double(ToneStats::kBins - 1) * 8.0 - 4.0);
                    break;
                }
            }
            // Camera adaptation: a camera re-exposes a brighter or darker scene partly. The key
            // scale k = (Lavg_photo / Lavg_frame)^adaptation (log-averages; 0 = none, 1 =
            // Reinhard's full normalisation). An unmoved sun has k = 1.
            const double log_avg_ratio = (p.log_photo - stats.log_sum) / std::max(1.0, stats.samples);
            const double k = std::pow(std::exp2(log_avg_ratio), s.adaptation);  // (log2 sums)
            frame.key_scale = k;
            white = std::max(1.0, white * k);
            if (s.tonemap == "reinhard-local") tonemap_reinhard_local(frame.image, k, white, ctx);
            else tonemap_reinhard(frame.image, k, white, ctx);
        } else {
            for (float& v : frame.image.data()) v = std::min(v, 1.0f);
        }
        // The photo's glare around the new sun, as a screen layer on the displayed frame:
        // o = 1 - (1 - o)(1 - g), g = scale x profile(d / stretch). Glare is the camera's
        // (bloom, veiling), not the scene's, so it is not in frame.hdr. Over the foreground at
        // a tenth of its strength: veiling glare does cover it, but a full-strength disc over a
        // dark ground read as a stain (and false suns made one).
        if (glare_moves) {
            const int y0 = std::max(0, gcy - gr), y1 = std::min(h, gcy + gr);
            const int x0 = std::max(0, gcx - gr), x1 = std::min(w, gcx + gr);
            if (y1 > y0 && x1 > x0)
                parallel_ranges(y1 - y0, ctx, [&](int ya, int yb) {
                    for (int y = y0 + ya; y < y0 + yb; ++y) {
                        float* pi = frame.image.row(y);
                        for (int x = x0; x < x1; ++x) {
                            const float dd = std::sqrt(float((x - gcx) * (x - gcx) + (y - gcy) * (y - gcy)));
                            const int bin = int(dd * inv_bin);
                            if (bin >= gbins) continue;
                            const float a = alpha.at(x, y, 0);
                            const float wgt = a + 0.1f * (1.0f - a);
                            const float u = std::clamp((g_out - dd) / (g_out - g_in), 0.0f, 1.0f);
                            const float gp = glare_lum[std::size_t(bin)];
                            const float gl = gp * gp * u * u * (3.0f - 2.0f * u);
                            for (int c = 0; c < 3; ++c) {
                                const float g = std::min(1.0f, wgt * gscale[c] * gl);
                                float& o = pi[3 * x + c];
                                o = 1.0f - (1.0f - std::min(o, 1.0f)) * (1.0f - g);
                            }
                        }
                    }
                });
        }
    }
    // A monochrome photo stays monochrome: the frame's Rec.709 luminance in every channel.
    if (p.grayscale)
        for (ImageF* im : {&frame.image, &frame.hdr})
            parallel_ranges(h, ctx, [&](int ya, int yb) {
                for (int y = ya; y < yb; ++y) {
                    float* o = im->row(y);
                    for (int x = 0; x < w; ++x, o += 3) {
                        const float lum = 0.2126f * o[0] + 0.7152f * o[1] + 0.0722f * o[2];
                        o[0] = o[1] = o[2] = lum;
                    }
                }
            });
    if (s.keep_aovs) {
        frame.aovs["sky_render_original"] = analysis::detail::upsample(p.cr0, w, h, ctx);
        frame.aovs["sky_render"] = pyramid_expand(cr1, w, h, ctx);
        frame.aovs["sky"] = std::move(sky_aov);
        frame.aovs["foreground"] = std::move(fg_aov);
        ImageF sun_layer(w, h, 3, 0.0f);
        if (!sun_disc.values.empty())
            for (int y = 0; y < sun_disc.values.height(); ++y)
                for (int x = 0; x < sun_disc.values.width(); ++x)
                    for (int c = 0; c < 3; ++c)
                        sun_layer.at(sun_disc.x0 + x, sun_disc.y0 + y, c) = sun_disc.values.at(x, y, c);
        frame.aovs["sun"] = std::move(sun_layer);
        frame.aovs["sky_alpha"] = sc.sky_alpha;
        frame.aovs["cloud_mask"] = sc.cloud_mask;
    }
    frame.buffers = std::move(buf);
    return Status::ok();
}

}  // namespace sunshift::render
