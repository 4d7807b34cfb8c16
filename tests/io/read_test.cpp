// Reading: every sample type and channel count decodes to the linear value it stands for;
// orientation is applied; alpha is kept aside; the shared photos all read.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <sunshift/core/color.h>
#include <sunshift/io/image_io.h>

#include "support/test_env.h"

using namespace sunshift;
using sunshift::test::TempDir;

namespace {

// Write raw samples with OpenImageIO itself (independent of sunshift's writer).
template <class T>
void write_raw(const std::string& path, int w, int h, int nch, OIIO::TypeDesc type,
               const std::vector<T>& data, int orientation = 1, const char* colorspace = nullptr) {
    OIIO::ImageSpec spec(w, h, nch, type);
    if (nch == 2 || nch == 4) spec.alpha_channel = nch - 1;
    if (orientation != 1) spec.attribute("Orientation", orientation);
    if (colorspace) spec.attribute("oiio:ColorSpace", colorspace);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    REQUIRE(out->open(path, spec));
    // The buffer holds T (the file's sample type is the spec's): passing `type` here read a
    // float buffer as halves.
    REQUIRE(out->write_image(OIIO::TypeDesc(OIIO::BaseTypeFromC<T>::value), data.data()));
    REQUIRE(out->close());
}

}  // namespace

TEST_CASE("8-bit grey PNG decodes through the sRGB curve and is replicated to RGB", "[io]") {
    TempDir dir;
    const std::vector<std::uint8_t> px = {0, 64, 128, 255, 10, 200};
    write_raw((dir / "g.png").string(), 3, 2, 1, OIIO::TypeDesc::UINT8, px);
    io::LoadedImage img;
    REQUIRE(io::read_image((dir / "g.png").string(), img).is_ok());
    REQUIRE(img.rgb.width() == 3);
    REQUIRE(img.rgb.height() == 2);
    REQUIRE(img.alpha.empty());
    CHECK(img.info.transfer == io::Transfer::srgb);
    for (int i = 0; i < 6; ++i) {
        const float expect = float(srgb_to_linear(px[std::size_t(i)] / 255.0));
        for (int c = 0; c < 3; ++c) REQUIRE(img.rgb.at(i % 3, i / 3, c) == expect);
    }
}

TEST_CASE("16-bit RGBA PNG: colour decoded, alpha kept aside unpremultiplied", "[io]") {
    TempDir dir;
    // One pixel of half-transparent mid-grey, one opaque white.
    const std::vector<std::uint16_t> px = {32768, 32768, 32768, 32768, 65535, 65535, 65535, 65535};
    write_raw((dir / "a.png").string(), 2, 1, 4, OIIO::TypeDesc::UINT16, px);
    io::LoadedImage img;
    REQUIRE(io::read_image((dir / "a.png").string(), img, {200, 1}).is_ok());
    REQUIRE(img.alpha.width() == 2);
    CHECK(img.info.bits_per_sample == 16);
    CHECK(img.rgb.at(0, 0, 0) == float(srgb_to_linear(32768 / 65535.0)));
    CHECK(img.alpha.at(0, 0, 0) == Approx(32768 / 65535.0).epsilon(1e-6));
    CHECK(img.rgb.at(1, 0, 2) == 1.0f);
    CHECK(img.alpha.at(1, 0, 0) == 1.0f);
}

TEST_CASE("grey + alpha (2 channels) gives grey RGB and alpha", "[io]") {
    TempDir dir;
    const std::vector<std::uint8_t> px = {255, 0, 0, 255};
    write_raw((dir / "ga.png").string(), 2, 1, 2, OIIO::TypeDesc::UINT8, px);
    io::LoadedImage img;
    REQUIRE(io::read_image((dir / "ga.png").string(), img, {200, 1}).is_ok());
    CHECK(img.rgb.at(0, 0, 1) == 1.0f);
    CHECK(img.alpha.at(0, 0, 0) == 0.0f);
    CHECK(img.rgb.at(1, 0, 0) == 0.0f);
    CHECK(img.alpha.at(1, 0, 0) == 1.0f);
}

TEST_CASE("half EXR and float TIFF are taken as linear: NaN is replaced and counted", "[io]") {
    TempDir dir;
    const std::vector<float> px = {0.5f, 2.0f, 1000.0f, std::nanf(""), 0.0f, 0.25f};
    write_raw((dir / "h.exr").string(), 2, 1, 3, OIIO::TypeDesc::HALF, px);
    write_raw((dir / "f.tif").string(), 2, 1, 3, OIIO::TypeDesc::FLOAT, px);
    for (const char* name : {"h.exr", "f.tif"}) {
        INFO(name);
        io::LoadedImage img;
        REQUIRE(io::read_image((dir / name).string(), img, {200, 1}).is_ok());
        CHECK(img.info.transfer == io::Transfer::linear);
        CHECK(img.rgb.at(0, 0, 0) == 0.5f);
        CHECK(img.rgb.at(0, 0, 1) == 2.0f);
        CHECK(img.rgb.at(0, 0, 2) == 1000.0f);  // exact in half too
        CHECK(img.rgb.at(1, 0, 0) == 0.0f);
        CHECK(img.nonfinite_samples == 1);
    }
}

TEST_CASE("8-bit data labelled linear is not sRGB-decoded", "[io]") {
    TempDir dir;
    const std::vector<std::uint8_t> px = {51, 102, 255};
    // PNG stores "linear" as gAMA 1.0.
    write_raw((dir / "l.png").string(), 1, 1, 3, OIIO::TypeDesc::UINT8, px, 1, "Linear");
    io::LoadedImage img;
    REQUIRE(io::read_image((dir / "l.png").string(), img, {200, 1}).is_ok());
    CHECK(img.info.transfer == io::Transfer::linear);
    CHECK(img.rgb.at(0, 0, 0) == Approx(0.2f));
    CHECK(img.rgb.at(0, 0, 1) == Approx(0.4f));
}

TEST_CASE("EXIF orientation 6 (rotated 90 cw) is applied on read", "[io]") {
    TempDir dir;
    // Stored 3x2 grey image: top row 0 10 20, bottom row 30 40 50 (codes).
    const std::vector<std::uint8_t> px = {0, 10, 20, 30, 40, 50};
    write_raw((dir / "o.tif").string(), 3, 2, 1, OIIO::TypeDesc::UINT8, px, 6);
    io::LoadedImage img;
    REQUIRE(io::read_image((dir / "o.tif").string(), img).is_ok());
    REQUIRE(img.info.orientation == 6);
    REQUIRE(img.rgb.width() == 2);
    REQUIRE(img.rgb.height() == 3);
    CHECK(img.info.width == 2);
    CHECK(img.info.stored_width == 3);
    // Upright top row is the stored left column read bottom to top: 30, 0.
    const auto& t = srgb8_to_linear_table();
    CHECK(img.rgb.at(0, 0, 0) == t[30]);
    CHECK(img.rgb.at(1, 0, 0) == t[0]);
    CHECK(img.rgb.at(1, 2, 0) == t[20]);
    // And it can be switched off.
    io::ReadSettings raw;
    raw.apply_orientation = false;
    REQUIRE(io::read_image((dir / "o.tif").string(), img, raw).is_ok());
    CHECK(img.rgb.width() == 3);
}

TEST_CASE("results of reading do not depend on threads or tile size", "[io][determinism]") {
    io::LoadedImage a, b;
    const std::string p = test::example_photo().string();
    REQUIRE(io::read_image(p, a, {}, ExecContext(ExecSettings{1, 64, 0})).is_ok());
    REQUIRE(io::read_image(p, b, {}, ExecContext(ExecSettings{3, 37, 0})).is_ok());
    REQUIRE(a.rgb == b.rgb);
}

TEST_CASE("every shared photo reads, upright, with sane linear values", "[io][photos][collection]") {
    namespace fs = std::filesystem;
    int count = 0;
    for (const auto& entry : fs::recursive_directory_iterator(test::collection_dir())) {
        const std::string ext = entry.path().extension().string();
        if (ext != ".jpg" && ext != ".png" && ext != ".exr" && ext != ".hdr") continue;
        INFO(entry.path().string());
        io::LoadedImage img;
        const Status s = io::read_image(entry.path().string(), img);
        REQUIRE(s.is_ok());
        // The header as OpenImageIO reports it, independently of our reader.
        auto in = OIIO::ImageInput::open(entry.path().string());
        REQUIRE(in);
        CHECK(img.rgb.width() == in->spec().width);
        CHECK(img.rgb.height() == in->spec().height);
        const bool ldr = ext == ".jpg" || ext == ".png";
        CHECK(img.info.transfer == (ldr ? io::Transfer::srgb : io::Transfer::linear));
        float lo = 1e30f, hi = -1e30f;
        for (float v : img.rgb.data()) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        CHECK(lo >= 0.0f);
        if (ldr) CHECK(hi <= 1.0f);
        CHECK(hi > 0.05f);
        ++count;
    }
    CHECK(count >= 38);
}
