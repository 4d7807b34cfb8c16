// Whole-image statistics on constructed images with known answers.
#include <catch2/catch.hpp>

#include <sunshift/core/stats.h>

using namespace sunshift;

TEST_CASE("image_stats of a constant image and a half-clipped image", "[core]") {
    ImageF img(40, 30, 3, 0.25f);
    ImageStats s = image_stats(img, ExecContext(ExecSettings{2, 16, 0}));
    for (int c = 0; c < 3; ++c) {
        CHECK(s.mean[std::size_t(c)] == Approx(0.25));
        CHECK(s.min[std::size_t(c)] == 0.25);
        CHECK(s.max[std::size_t(c)] == 0.25);
    }
    CHECK(s.mean_luminance == Approx(0.25));
    CHECK(s.clipped_fraction == 0.0);
    // Left half saturated in red only: half the pixels count as clipped.
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 20; ++x) img.at(x, y, 0) = 1.0f;
    s = image_stats(img);
    CHECK(s.clipped_fraction == Approx(0.5));
    CHECK(s.mean[0] == Approx(0.625));
    CHECK(s.max[0] == 1.0);
    CHECK(s.pixels == 1200);
}
