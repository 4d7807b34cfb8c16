// ImageF storage and EXIF orientation (closed forms: where each corner goes).
#include <catch2/catch.hpp>

#include <sunshift/core/image.h>

using sunshift::ImageF;

namespace {
// A 3x2 image whose single channel holds 10*y + x, so every pixel is identifiable.
ImageF numbered() {
    ImageF img(3, 2, 1);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) img.at(x, y, 0) = float(10 * y + x);
    return img;
}
}  // namespace

TEST_CASE("ImageF is zero-filled, interleaved and row-major", "[core]") {
    ImageF img(4, 3, 3);
    REQUIRE(img.size() == 36);
    for (float v : img.data()) REQUIRE(v == 0.0f);
    img.at(2, 1, 1) = 5.0f;
    REQUIRE(img.data()[(1 * 4 + 2) * 3 + 1] == 5.0f);
    REQUIRE(img.row(1) == img.data().data() + 12);
    REQUIRE_THROWS(ImageF(-1, 2, 3));
}

TEST_CASE("EXIF orientation puts the stored top-left pixel where TIFF 6.0 says", "[core]") {
    const ImageF src = numbered();  // stored top-left = 0, top-right = 2, bottom-left = 10
    // For each orientation: the upright image's top-left value and its size.
    struct Case { int o; int w; int h; float top_left; float top_right; };
    const Case cases[] = {
        {1, 3, 2, 0, 2},  {2, 3, 2, 2, 0},  {3, 3, 2, 12, 10}, {4, 3, 2, 10, 12},
        {5, 2, 3, 0, 10}, {6, 2, 3, 10, 0}, {7, 2, 3, 12, 2},  {8, 2, 3, 2, 12},
    };
    for (const Case& c : cases) {
        INFO("orientation " << c.o);
        const ImageF up = sunshift::apply_orientation(src, c.o);
        REQUIRE(up.width() == c.w);
        REQUIRE(up.height() == c.h);
        CHECK(up.at(0, 0, 0) == c.top_left);
        CHECK(up.at(c.w - 1, 0, 0) == c.top_right);
    }
}

TEST_CASE("orientation 6 (90 cw) followed by 8 (90 ccw) is the identity", "[core]") {
    const ImageF src = numbered();
    REQUIRE(sunshift::apply_orientation(sunshift::apply_orientation(src, 6), 8) == src);
    REQUIRE(sunshift::apply_orientation(sunshift::apply_orientation(src, 3), 3) == src);
    REQUIRE(sunshift::apply_orientation(src, 0) == src);  // invalid values are the identity
}
