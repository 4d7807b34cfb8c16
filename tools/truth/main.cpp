// sunshift_truth: make a hand-checked cloud (and sky) ground-truth pair from a photo and a
// recipe, in the folder layout `sunshift evaluate` reads (images/, masks_cloud/, masks_sky/),
// plus a check/ overlay to look at.
//
// A recipe is what the annotator decided by looking at the photo, written down so that the
// masks can be made again and reviewed line by line:
//
//   photo NAME.jpg            the source photo (looked up in --photos DIR)
//   width 640                 resize to this width (area filter; the masks are this size)
//   blur 1                    box radius (pixels, after resizing) of the colour the rules read
//   sky_mask no               write no masks_sky/ file (a landscape whose ground is only
//                               unscored here: its sky is scored against other truth)
//   cloud_mask no             write no masks_cloud/ file (a landscape scored for its sky
//                               only: no cloud label is then needed)
//   LABEL_where F < V         every pixel whose colour feature F (of the blurred pixel) is
//   LABEL_where F > V           below / above V gets LABEL
//   LABEL_where F < V in x y x y ...   the same, only inside the polygon (a dark palm or a
//                               ridge against a brighter sky, within the box around it)
//   poly LABEL x y x y ...    every pixel inside the polygon (pixels of the resized photo)
//                               gets LABEL
//
// LABEL is cloud, clear, unscored, or ground (not sky; unscored for clouds). The rules and
// polygons are applied in the recipe's order, a later one overriding an earlier one; a pixel
// no rule reaches is unscored (the band between a cloud bound and a clear bound: thin or
// ambiguous cloud edges).
//
// Features (display-encoded values in [0, 1]): `saturation` (max - min) / max, the HSV
// saturation (clear sky is saturated blue, cloud is grey-white); `value` max(R, G, B);
// `luminance` Rec.709 luma of the display values; `warmth` (R - B) / (R + B). The annotator
// chooses the feature and the bounds per photo from the overlay, and puts a polygon wherever
// a rule is wrong (the sun's glare, a dark cloud base as saturated as the sky, a kite).
// None of them is HYTA's B / R threshold: the truth must not be the method it scores.
//
// Masks: masks_cloud 255 cloud, 0 clear, 128 unscored; masks_sky 255 sky, 0 ground.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;
using OIIO::ImageBuf;
using OIIO::ImageSpec;
using OIIO::ROI;
using OIIO::TypeDesc;

enum class Label : unsigned char { clear, cloud, unscored, ground };

// One labelling step: a feature bound or a polygon.
struct Step {
    Label label = Label::unscored;
    std::string feature;     // empty: a polygon
    bool below = true;       // feature < value (else >)
    double value = 0.0;
    std::vector<double> xy;  // polygon x0 y0 x1 y1 ...
};

struct Recipe {
    std::string photo;
    int width = 640;
    int blur = 1;
    bool sky_mask = true;
    bool cloud_mask = true;
    std::vector<Step> steps;
};

[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "sunshift_truth: error: %s\n", what.c_str());
    std::exit(2);
}

double feature(const std::string& name, const float* p);

bool parse_label(const std::string& s, Label& l) {
    if (s == "cloud") l = Label::cloud;
    else if (s == "clear") l = Label::clear;
    else if (s == "unscored") l = Label::unscored;
    else if (s == "ground") l = Label::ground;
    else return false;
    return true;
}

Recipe read_recipe(const fs::path& p) {
    std::ifstream f(p);
    if (!f) fail(p.string() + ": cannot be read");
    Recipe r;
    std::string line;
    int n = 0;
    while (std::getline(f, line)) {
        ++n;
        if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key)) continue;
        const std::string at = p.string() + ":" + std::to_string(n) + ": ";
        if (key == "photo") {
            if (!(ss >> r.photo)) fail(at + "photo needs a file name");
        } else if (key == "width") {
            if (!(ss >> r.width) || r.width < 16) fail(at + "width needs a number >= 16");
        } else if (key == "blur") {
            if (!(ss >> r.blur) || r.blur < 0) fail(at + "blur needs a number >= 0");
        } else if (key == "sky_mask") {
            std::string v;
            if (!(ss >> v) || (v != "yes" && v != "no")) fail(at + "sky_mask needs yes or no");
            r.sky_mask = v == "yes";
        } else if (key == "cloud_mask") {
            std::string v;
            if (!(ss >> v) || (v != "yes" && v != "no")) fail(at + "cloud_mask needs yes or no");
            r.cloud_mask = v == "yes";
        } else if (key.size() > 6 && key.ends_with("_where")) {
            Step st;
            std::string op;
            if (!parse_label(key.substr(0, key.size() - 6), st.label))
                fail(at + "the label of LABEL_where must be cloud, clear, unscored or ground");
            if (!(ss >> st.feature >> op >> st.value) || (op != "<" && op != ">"))
                fail(at + "expected " + key + " FEATURE < VALUE (or >)");
            st.below = op == "<";
            feature(st.feature, nullptr);  // an unknown name fails here, with the line
            std::string in;
            if (ss >> in) {
                if (in != "in") fail(at + "expected 'in x y x y ...' after the bound");
                double v;
                while (ss >> v) st.xy.push_back(v);
                if (st.xy.size() < 6 || st.xy.size() % 2) fail(at + "a polygon needs 3 or more x y pairs");
            }
            r.steps.push_back(std::move(st));
        } else if (key == "poly") {
            Step st;
            std::string label;
            if (!(ss >> label) || !parse_label(label, st.label))
                fail(at + "polygon label must be cloud, clear, unscored or ground");
            double v;
            while (ss >> v) st.xy.push_back(v);
            if (st.xy.size() < 6 || st.xy.size() % 2) fail(at + "a polygon needs 3 or more x y pairs");
            r.steps.push_back(std::move(st));
        } else {
            fail(at + "unknown key '" + key + "'");
        }
    }
    if (r.photo.empty()) fail(p.string() + ": no photo line");
    return r;
}

// The feature `name` of a display-encoded pixel; p == nullptr only checks the name.
double feature(const std::string& name, const float* p) {
    static const float zero[3] = {0, 0, 0};
    if (!p) p = zero;
    const double r = p[0], g = p[1], b = p[2];
    const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
    if (name == "saturation") return mx > 0 ? (mx - mn) / mx : 0.0;
    if (name == "value") return mx;
    if (name == "luminance") return 0.2126 * r + 0.7152 * g + 0.0722 * b;
    if (name == "warmth") return r + b > 0 ? (r - b) / (r + b) : 0.0;
    fail("unknown feature '" + name + "' (saturation, value, luminance, warmth)");
}

// Even-odd test of the pixel centre (x + 0.5, y + 0.5).
bool inside(const Step& poly, double x, double y) {
    bool in = false;
    const std::size_t n = poly.xy.size() / 2;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const double xi = poly.xy[2 * i], yi = poly.xy[2 * i + 1];
        const double xj = poly.xy[2 * j], yj = poly.xy[2 * j + 1];
        if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
    }
    return in;
}

void write(const ImageBuf& img, const fs::path& p) {
    if (!img.write(p.string())) fail(p.string() + ": " + img.geterror());
}

}  // namespace

int main(int argc, char** argv) {
    std::string photos, out;
    std::vector<std::string> recipes;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--photos" && i + 1 < argc) photos = argv[++i];
        else if (a == "-o" && i + 1 < argc) out = argv[++i];
        else if (a == "-h" || a == "--help") {
            std::printf("usage: sunshift_truth --photos DIR -o OUT RECIPE...\n"
                        "Makes OUT/images, OUT/masks_cloud, OUT/masks_sky and OUT/check from each recipe\n"
                        "(the recipe format is described at the top of tools/truth/main.cpp).\n");
            return 0;
        } else recipes.push_back(a);
    }
    if (photos.empty() || out.empty() || recipes.empty()) fail("usage: sunshift_truth --photos DIR -o OUT RECIPE...");
    for (const char* sub : {"images", "masks_cloud", "masks_sky", "check"}) fs::create_directories(fs::path(out) / sub);

    for (const auto& rp : recipes) {
        const Recipe r = read_recipe(rp);
        ImageBuf src((fs::path(photos) / r.photo).string());
        if (!src.read(0, 0, true, TypeDesc::FLOAT)) fail(r.photo + ": " + src.geterror());
        const ImageSpec& s0 = src.spec();
        const int w = std::min(r.width, s0.width);
        const int h = int(std::lround(double(s0.height) * w / s0.width));
        ImageBuf small = w == s0.width ? src : OIIO::ImageBufAlgo::resize(src, "", 0, ROI(0, w, 0, h, 0, 1, 0, s0.nchannels));
        std::vector<float> px(std::size_t(w) * h * 3);
        small.get_pixels(ROI(0, w, 0, h, 0, 1, 0, 3), TypeDesc::FLOAT, px.data());
        // The colour the rules read: a box mean of radius `blur` (JPEG noise and blocking).
        std::vector<float> col(px.size());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double acc[3] = {0, 0, 0};
                int n = 0;
                for (int dy = -r.blur; dy <= r.blur; ++dy)
                    for (int dx = -r.blur; dx <= r.blur; ++dx) {
                        const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
                        for (int c = 0; c < 3; ++c) acc[c] += px[3 * (std::size_t(yy) * w + xx) + c];
                        ++n;
                    }
                for (int c = 0; c < 3; ++c) col[3 * (std::size_t(y) * w + x) + c] = float(acc[c] / n);
            }
        std::vector<Label> label(std::size_t(w) * h, Label::unscored);
        std::size_t counts[4] = {0, 0, 0, 0};
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t i = std::size_t(y) * w + x;
                const float* c = &col[3 * i];
                Label l = Label::unscored;
                for (const auto& st : r.steps) {
                    bool hit;
                    if (st.feature.empty()) {
                        hit = inside(st, x + 0.5, y + 0.5);
                    } else {
                        const double v = feature(st.feature, c);
                        hit = (st.below ? v < st.value : v > st.value) && (st.xy.empty() || inside(st, x + 0.5, y + 0.5));
                    }
                    if (hit) l = st.label;
                }
                label[i] = l;
                ++counts[int(l)];
            }

        ImageBuf cloud(ImageSpec(w, h, 1, TypeDesc::UINT8)), sky(ImageSpec(w, h, 1, TypeDesc::UINT8));
        ImageBuf check(ImageSpec(w, h, 3, TypeDesc::UINT8));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Label l = label[std::size_t(y) * w + x];
                const float cv = l == Label::cloud ? 1.0f : l == Label::clear ? 0.0f : 128.0f / 255.0f;
                cloud.setpixel(x, y, &cv);
                const float sv = l == Label::ground ? 0.0f : 1.0f;
                sky.setpixel(x, y, &sv);
                // The photo with cloud tinted red, clear sky tinted green, unscored grey,
                // ground darkened: every label is visible against the colour it was read from.
                const float* p = &px[3 * (std::size_t(y) * w + x)];
                float o[3] = {p[0], p[1], p[2]};
                const float tint[4][3] = {{0.1f, 0.9f, 0.2f}, {1.0f, 0.15f, 0.1f}, {0.5f, 0.5f, 0.5f}, {0, 0, 0}};
                const float k = l == Label::ground ? 0.7f : 0.45f;
                for (int c = 0; c < 3; ++c) o[c] = (1 - k) * o[c] + k * tint[int(l)][c];
                check.setpixel(x, y, o);
            }
        const std::string stem = fs::path(r.photo).stem().string();
        // The pixels only: the source's metadata (IPTC blocks that OpenImageIO cannot
        // re-encode, camera fields that no longer describe a resized copy) stays behind.
        ImageSpec jspec(w, h, 3, TypeDesc::UINT8);
        jspec.attribute("Compression", "jpeg:92");
        ImageBuf jpg(jspec);
        jpg.set_pixels(ROI(0, w, 0, h, 0, 1, 0, 3), TypeDesc::FLOAT, px.data());
        write(jpg, fs::path(out) / "images" / (stem + ".jpg"));
        if (r.cloud_mask) write(cloud, fs::path(out) / "masks_cloud" / (stem + ".png"));
        if (r.sky_mask) write(sky, fs::path(out) / "masks_sky" / (stem + ".png"));
        else if (counts[int(Label::ground)] > 0) fail(rp + ": ground labels need sky_mask yes");
        write(check, fs::path(out) / "check" / (stem + ".png"));
        const double all = double(w) * h;
        std::printf("%s: %dx%d  cloud %.1f %%  clear %.1f %%  unscored %.1f %%  ground %.1f %%\n", stem.c_str(), w, h,
                    100 * counts[1] / all, 100 * counts[0] / all, 100 * counts[2] / all, 100 * counts[3] / all);
    }
    return 0;
}
