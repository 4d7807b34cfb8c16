// The sun's path over a sequence (include/sunshift/sequence/path.h).
#include <sunshift/sequence/path.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

namespace sunshift::sequence {

Status parse_key(const std::string& text, SunKey& out) {
    SunKey k;
    int n = 0;
    double a = 0, b = 0;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%d:px:%lf,%lf%c", &n, &a, &b, &tail) == 3) {
        k.pixel = true;
    } else if (std::sscanf(text.c_str(), "%d:%lf,%lf%c", &n, &a, &b, &tail) == 3) {
        k.pixel = false;
        if (a < -90 || a > 90) return Status::invalid_argument("--key '" + text + "': elevation must be in [-90, 90]");
    } else {
        return Status::invalid_argument("--key '" + text + "': want FRAME:ELEVATION,AZIMUTH or FRAME:px:X,Y");
    }
    if (n < 0) return Status::invalid_argument("--key '" + text + "': the frame must be >= 0");
    k.frame = n;
    k.a = a;
    k.b = b;
    out = k;
    return Status::ok();
}

Status parse_ease(const std::string& text, Ease& out) {
    if (text == "linear") out = Ease::linear;
    else if (text == "smooth") out = Ease::smooth;
    else return Status::invalid_argument("--ease must be linear or smooth, got '" + text + "'");
    return Status::ok();
}

Status load_path_json(const std::string& file, SunPath& out) {
    std::ifstream in(file);
    if (!in) return Status::bad_input(file + ": cannot read the keyframe file");
    nlohmann::json j;
    try {
        in >> j;
        SunPath p;
        if (j.contains("ease")) SUNSHIFT_RETURN_IF_ERROR(parse_ease(j.at("ease").get<std::string>(), p.ease));
        for (const auto& k : j.at("keys")) {
            SunKey s;
            s.frame = k.at("frame").get<int>();
            if (k.contains("x")) {
                s.pixel = true;
                s.a = k.at("x").get<double>();
                s.b = k.at("y").get<double>();
            } else {
                s.a = k.at("elevation").get<double>();
                s.b = k.at("azimuth").get<double>();
            }
            p.keys.push_back(s);
        }
        out = p;
    } catch (const std::exception& e) {
        return Status::bad_input(file + ": not a keyframe file (" + e.what() +
                                 "); want {\"ease\": ..., \"keys\": [{\"frame\": N, \"elevation\": E, \"azimuth\": A}, ...]}");
    }
    return Status::ok();
}

Status validate(SunPath& p) {
    if (p.keys.size() < 2) return Status::invalid_argument("a sun path needs two keys or more (--key FRAME:EL,AZ)");
    std::sort(p.keys.begin(), p.keys.end(), [](const SunKey& a, const SunKey& b) { return a.frame < b.frame; });
    for (std::size_t i = 1; i < p.keys.size(); ++i) {
        if (p.keys[i].frame == p.keys[i - 1].frame)
            return Status::invalid_argument("two sun keys at frame " + std::to_string(p.keys[i].frame));
        if (p.keys[i].pixel != p.keys[0].pixel)
            return Status::invalid_argument("sun keys mix angles and image points: use one kind");
    }
    for (const SunKey& k : p.keys)
        if (!k.pixel && (k.a < -90 || k.a > 90)) return Status::invalid_argument("a key's elevation is outside [-90, 90]");
    return Status::ok();
}

render::SunSettings sun_at(const SunPath& p, int frame, const render::SunSettings& base) {
    render::SunSettings s = base;
    const std::vector<SunKey>& k = p.keys;
    std::size_t i = 0;
    while (i + 2 < k.size() && frame >= k[i + 1].frame) ++i;  // the segment [k[i], k[i+1]]
    double u = double(frame - k[i].frame) / double(k[i + 1].frame - k[i].frame);
    u = std::clamp(u, 0.0, 1.0);
    if (p.ease == Ease::smooth) u = u * u * (3.0 - 2.0 * u);
    const double a = k[i].a + u * (k[i + 1].a - k[i].a), b = k[i].b + u * (k[i + 1].b - k[i].b);
    if (k[i].pixel) {
        s.placement = render::SunPlacement::pixel;
        s.x_px = a;
        s.y_px = b;
    } else {
        s.placement = render::SunPlacement::angles;
        s.elevation_deg = a;
        s.azimuth_deg = b;
    }
    return s;
}

}  // namespace sunshift::sequence
