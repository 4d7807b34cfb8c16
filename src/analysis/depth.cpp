// Scene depth (paper 4.2) and its refinement for lighting effects (5.3, figure 10).
//
// Sources, in order of preference: a depth map from the user (any format OIIO reads; its
// first channel as stored, not colour-decoded), an ONNX monocular-depth network through
// OpenCV's dnn module, or our classical default that needs no model:
//  - ground-plane prior: a pixel whose ray descends below the horizon by elevation e < 0
//    meets flat ground at distance camera_height / sin(-e) (metres, capped at
//    max_distance): near at the bottom of the frame, growing toward the horizon;
//  - haze cue for what stands above the horizon (mountains, trees, buildings): the dark
//    channel prior (He, Sun & Tang 2009), transmission t = 1 - 0.95 min_patch min_c (I / A)
//    with A the mean sky colour, and Beer-Lambert distance -ln(t) / beta;
//  - edge-aware smoothing of log-depth with the guided filter (grey guide).
// The classical estimate is computed at a working height of at most 768 px and upsampled
// bilinearly (depth drives shadows and haze, which are smooth; this keeps a 12 MP photo fast).
//
// Refinement (figure 10): the network (or our prior) gives no sensible depth for the sky. We
// order the layers: foreground in [0, f_end] (log-distance, near..far), clouds in
// [c_start, c_end] (dense cloud nearest), clear sky at sky_value, the sun at 1; blended by
// the soft sky alpha and cloud mask, "inverted" as the paper's so far = high. The metric map
// gives clouds cloud_distance + (1 - cloud) * cloud_depth metres and the clear sky
// sky_distance, by the binary sky mask.
#include <sunshift/analysis/analyze.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <OpenImageIO/imageio.h>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <sunshift/core/camera.h>

#include "imaging/filters.h"

namespace sunshift::analysis {
namespace {

ImageF resize_to(const ImageF& src, int w, int h) {
    if (src.width() == w && src.height() == h) return src;
    cv::Mat in(src.height(), src.width(), CV_32FC(src.channels()), const_cast<float*>(src.data().data()));
    ImageF out(w, h, src.channels());
    cv::Mat o(h, w, CV_32FC(src.channels()), out.data().data());
    cv::resize(in, o, cv::Size(w, h), 0, 0, w < src.width() ? cv::INTER_AREA : cv::INTER_LINEAR);
    return out;
}

// Turn raw values into metres by kind; `near`/`far` bound the relative mapping.
Status to_metric(ImageF& d, DepthKind kind, double far_m, const std::string& what) {
    double lo = INFINITY, hi = -INFINITY;
    for (float v : d.data()) {
        if (!std::isfinite(v)) return Status::bad_input(what + ": depth has NaN or infinite values");
        lo = std::min(lo, double(v));
        hi = std::max(hi, double(v));
    }
    switch (kind) {
        case DepthKind::metric:
            if (lo < 0.0) return Status::bad_input(what + ": metric depth has negative values");
            for (float& v : d.data()) v = std::clamp(v, 0.1f, float(far_m));
            break;
        case DepthKind::inverse:
            if (lo < 0.0) return Status::bad_input(what + ": inverse depth has negative values");
            // Scale so the largest inverse depth (nearest) is at 2 m.
            for (float& v : d.data())
                v = float(std::clamp(hi > 0.0 ? 2.0 * hi / std::max(double(v), 1e-12) : far_m, 0.1, far_m));
            break;
        case DepthKind::relative:
            // Log mapping of [lo, hi] onto [2 m, far].
            for (float& v : d.data()) {
                const double t = hi > lo ? (v - lo) / (hi - lo) : 0.0;
                v = float(2.0 * std::pow(far_m / 2.0, t));
            }
            break;
    }
    return Status::ok();
}

Status depth_from_file(const std::string& path, int w, int h, const DepthSettings& s, ImageF& out) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return Status::bad_input(path + ": cannot read the depth map (" + OIIO::geterror() + ")");
    const OIIO::ImageSpec spec = in->spec();
    const double a_photo = double(w) / h, a_depth = double(spec.width) / spec.height;
    if (std::fabs(a_depth / a_photo - 1.0) > 0.01)
        return Status::bad_input(path + ": depth map is " + std::to_string(spec.width) + "x" +
                                 std::to_string(spec.height) + ", not the photo's aspect ratio (" +
                                 std::to_string(w) + "x" + std::to_string(h) + ")");
    ImageF raw(spec.width, spec.height, 1);
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, raw.data().data()))
        return Status::bad_input(path + ": corrupt depth map (" + in->geterror() + ")");
    SUNSHIFT_RETURN_IF_ERROR(to_metric(raw, s.kind, s.max_distance_m, path));
    out = resize_to(raw, w, h);
    return Status::ok();
}

Status depth_from_model(const std::string& path, const ImageF& display, const DepthSettings& s,
                        ImageF& out) {
    cv::dnn::Net net;
    try {
        net = cv::dnn::readNetFromONNX(path);
    } catch (const cv::Exception& e) {
        return Status::bad_input(path + ": cannot load the ONNX depth model (" + e.msg + ")");
    }
    if (net.empty()) return Status::bad_input(path + ": empty ONNX depth model");
    const int w = display.width(), h = display.height();
    cv::Mat rgb(h, w, CV_32FC3, const_cast<float*>(display.data().data()));
    const cv::Mat blob = cv::dnn::blobFromImage(rgb, 1.0, cv::Size(s.model_input, s.model_input),
                                                cv::Scalar(), false, false, CV_32F);
    cv::Mat result;
    try {
        net.setInput(blob);
        result = net.forward();
    } catch (const cv::Exception& e) {
        return Status::bad_input(path + ": depth model inference failed (" + e.msg + ")");
    }
    // Accept [1, 1, H, W], [1, H, W] or [H, W] outputs.
    const int dims = result.dims;
    if (dims < 2) return Status::bad_input(path + ": depth model output has fewer than 2 dimensions");
    const int oh = result.size[dims - 2], ow = result.size[dims - 1];
    if (std::int64_t(oh) * ow != std::int64_t(result.total()))
        return Status::bad_input(path + ": depth model output is not a single-channel map");
    ImageF raw(ow, oh, 1);
    std::copy(result.ptr<float>(), result.ptr<float>() + raw.size(), raw.data().begin());
    SUNSHIFT_RETURN_IF_ERROR(to_metric(raw, s.kind, s.max_distance_m, path));
    out = resize_to(raw, w, h);
    return Status::ok();
}

void classical_depth(const ImageF& display, const Scene& scene, const DepthSettings& s,
                     const ExecContext& ctx, ImageF& out) {
    const int W = display.width(), H = display.height();
    const double scale = std::min(1.0, 768.0 / H);
    const int w = std::max(1, int(std::lround(W * scale))), h = std::max(1, int(std::lround(H * scale)));
    const ImageF small = resize_to(display, w, h);
    const ImageF alpha = resize_to(scene.sky_alpha, w, h);

    CameraSettings cs;
    cs.vfov_deg = scene.camera.vfov_deg;
    cs.pitch_deg = scene.camera.pitch_deg;
    cs.roll_deg = scene.camera.roll_deg;
    const PinholeCamera cam(cs, w, h);

    // Atmospheric light A: mean sky colour (or the brightest row mean if there is no sky).
    double A[3] = {0, 0, 0}, n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double a = alpha.at(x, y, 0);
            for (int c = 0; c < 3; ++c) A[c] += a * small.at(x, y, c);
            n += a;
        }
    for (double& a : A) a = n > 1.0 ? std::max(0.05, a / n) : 1.0;
    ImageF dark(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = small.pixel(x, y);
            dark.at(x, y, 0) = float(std::min({p[0] / A[0], p[1] / A[1], p[2] / A[2]}));
        }
    const int patch = std::max(1, int(std::lround(s.haze_patch * h / 1000.0)));
    dark = imaging::min_filter(dark, patch, ctx);

    ImageF logd(w, h, 1);
    const double far = s.max_distance_m;
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const glm::dvec3 d = cam.direction(x + 0.5, y + 0.5);
                double dist;
                if (d.z < -1e-6) {
                    dist = std::min(far, s.camera_height_m / -d.z);
                } else {
                    const double t = std::clamp(1.0 - 0.95 * double(dark.at(x, y, 0)), 0.05, 1.0);
                    dist = std::clamp(-std::log(t) / s.haze_beta_per_m, 50.0, far);
                }
                logd.at(x, y, 0) = float(std::log(dist));
            }
    });
    const ImageF grey = imaging::grey_of(small, ctx);
    const int r = std::max(1, int(std::lround(s.smooth_radius * h / 1000.0)));
    ImageF smooth = imaging::guided_filter(grey, logd, r, 1e-3, ctx);
    for (float& v : smooth.data()) v = std::exp(v);
    out = resize_to(smooth, W, H);
}

}  // namespace

Status estimate_depth(const ImageF& /*linear*/, const ImageF& display, const Scene& scene,
                      const DepthSettings& s, const ExecContext& ctx, ImageF& depth,
                      ImageF& refined, DepthInfo& info) {
    const int w = display.width(), h = display.height();
    ImageF fg;
    switch (s.source) {
        case DepthSource::file:
            SUNSHIFT_RETURN_IF_ERROR(depth_from_file(s.file, w, h, s, fg));
            info.source = "file";
            break;
        case DepthSource::model:
            SUNSHIFT_RETURN_IF_ERROR(depth_from_model(s.model, display, s, fg));
            info.source = "model";
            break;
        case DepthSource::classical:
            classical_depth(display, scene, s, ctx, fg);
            info.source = "classical";
            break;
    }
    // Foreground range (binary ground pixels).
    double lo = INFINITY, hi = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (scene.sky_mask.at(x, y, 0) < 0.5f) {
                lo = std::min(lo, double(fg.at(x, y, 0)));
                hi = std::max(hi, double(fg.at(x, y, 0)));
            }
    if (!(hi > 0.0)) lo = hi = s.max_distance_m;
    info.near_m = lo;
    info.far_m = hi;
    const double llo = std::log(std::max(lo, 0.1)), lhi = std::log(std::max(hi, lo * 1.0001));
    depth = ImageF(w, h, 1);
    refined = ImageF(w, h, 1);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const double f = fg.at(x, y, 0);
                const double a = scene.sky_alpha.at(x, y, 0);
                const double c = scene.cloud_mask.empty() ? 0.0 : scene.cloud_mask.at(x, y, 0);
                const bool sun = !scene.sun_mask.empty() && scene.sun_mask.at(x, y, 0) > 0.5f;
                const double fn = s.f_end * std::clamp((std::log(std::max(f, 0.1)) - llo) / (lhi - llo), 0.0, 1.0);
                const double cloud_n = s.c_start + (1.0 - c) * (s.c_end - s.c_start);
                const double sky_n = sun ? 1.0 : c * cloud_n + (1.0 - c) * s.sky_value;
                refined.at(x, y, 0) = float((1.0 - a) * fn + a * sky_n);
                if (scene.sky_mask.at(x, y, 0) < 0.5f)
                    depth.at(x, y, 0) = float(f);
                else if (c > 0.5)
                    depth.at(x, y, 0) = float(s.cloud_distance_m + (1.0 - c) * s.cloud_depth_m);
                else
                    depth.at(x, y, 0) = float(s.sky_distance_m);
            }
    });
    return Status::ok();
}

}  // namespace sunshift::analysis
