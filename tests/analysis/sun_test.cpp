// The sun: flood fill from a click, automatic detection, bad clicks.
#include <catch2/catch.hpp>

#include <cmath>

#include <sunshift/analysis/analyze.h>
#include <sunshift/core/rng.h>

using namespace sunshift;
using namespace sunshift::analysis;

namespace {
// A sky with a clipped sun disc of radius r at (cx, cy), a soft glow, and +-3 code values
// of JPEG-like ringing noise.
ImageF sky_with_sun(int w, int h, double cx, double cy, double r) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Rng rng(hash_key(3, StageId::test, x, y, 0, 0));
            const double n = (rng.uniform_double() - 0.5) * 6.0 / 255.0;
            const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
            const double glow = 0.25 * std::exp(-(d - r) / (2 * r));
            float* p = img.pixel(x, y);
            if (d <= r) {
                p[0] = p[1] = p[2] = float(std::min(1.0, 1.0 + n));
            } else {
                p[0] = float(std::clamp(0.35 + glow + n, 0.0, 1.0));
                p[1] = float(std::clamp(0.55 + glow + n, 0.0, 1.0));
                p[2] = float(std::clamp(0.90 + glow * 0.3 + n, 0.0, 1.0));
            }
        }
    return img;
}
}  // namespace

TEST_CASE("a click floods the sun disc: centroid, radius, clipping", "[analysis][sun]") {
    const ImageF img = sky_with_sun(400, 300, 150.3, 120.7, 18.0);
    SunSettings s;
    s.mode = SunMode::click;
    s.click_x = 156;  // a little off centre
    s.click_y = 118;
    SunObservation o;
    ImageF mask;
    REQUIRE(detect_sun(img, ImageF(), s, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(o.source == "click");
    CHECK(o.x == Approx(150.3).margin(0.5));
    CHECK(o.y == Approx(120.7).margin(0.5));
    CHECK(o.radius_px == Approx(18.0).epsilon(0.05));
    CHECK(o.clipped);
    CHECK(mask.at(150, 120, 0) == 1.0f);
    CHECK(mask.at(150, 160, 0) == 0.0f);
}

TEST_CASE("automatic detection finds a compact saturated disc and rejects none", "[analysis][sun]") {
    const ImageF img = sky_with_sun(400, 300, 300.0, 80.0, 12.0);
    const ImageF sky(400, 300, 1, 1.0f);
    SunObservation o;
    ImageF mask;
    REQUIRE(detect_sun(img, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(o.source == "auto");
    CHECK(o.confidence >= 0.5);
    CHECK(o.x == Approx(300.0).margin(1.0));
    CHECK(o.y == Approx(80.0).margin(1.0));
    // A sky without any bright blob: no sun.
    ImageF plain(200, 100, 3, 0.5f);
    REQUIRE(detect_sun(plain, ImageF(200, 100, 1, 1.0f), SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(!o.present);
    // --no-sun: none, whatever the image holds.
    SunSettings none;
    none.mode = SunMode::none;
    REQUIRE(detect_sun(img, sky, none, ExecContext(), o, mask).is_ok());
    CHECK(!o.present);
    CHECK(o.source == "none");
}

TEST_CASE("automatic detection: a clipped glint with no glow around it is no sun", "[analysis][sun]") {
    // The same compact clipped disc, once with the sun's glare around it, once alone on a
    // flat sky (a glint: a reflection, a lamp) and once at the top of a white cloud.
    const ImageF sun = sky_with_sun(400, 300, 200.0, 120.0, 6.0);
    ImageF glint(400, 300, 3), cloud_top(400, 300, 3);
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x) {
            const double d = std::hypot(x + 0.5 - 200.0, y + 0.5 - 120.0);
            const bool disc = d <= 6.0;
            const bool cloud = y >= 120 && std::hypot(x + 0.5 - 200.0, y + 0.5 - 170.0) < 70.0;
            float* g = glint.pixel(x, y);
            float* c = cloud_top.pixel(x, y);
            g[0] = c[0] = disc ? 1.0f : 0.35f;
            g[1] = c[1] = disc ? 1.0f : 0.55f;
            g[2] = c[2] = disc ? 1.0f : 0.90f;
            if (cloud && !disc) c[0] = c[1] = c[2] = 0.85f;
        }
    const ImageF sky(400, 300, 1, 1.0f);
    SunObservation o;
    ImageF mask;
    REQUIRE(detect_sun(sun, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(o.falloff >= 0.5);
    for (const ImageF* img : {&glint, &cloud_top}) {
        REQUIRE(detect_sun(*img, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
        CHECK(!o.present);
        CHECK(o.source == "none");
        CHECK(o.confidence >= 0.5);  // it was the best candidate, and its shape is a sun's
        CHECK(o.falloff < 0.1);
        for (float v : mask.data()) REQUIRE(v == 0.0f);
    }
    // The glowing sun again, but with no sky seen around it (the sky mask only covers the
    // disc and 8 px beyond): nothing to test the glow in, so no sun.
    ImageF islet(400, 300, 1, 0.0f);
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x)
            if (std::hypot(x + 0.5 - 200.0, y + 0.5 - 120.0) <= 14.0) islet.at(x, y, 0) = 1.0f;
    REQUIRE(detect_sun(sun, islet, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(!o.present);
    CHECK(o.falloff == 0.0);
    // The candidate is kept (the CLI then asks for --sun): its seed inside the disc.
    CHECK(std::hypot(o.candidate_x + 0.5 - 200.0, o.candidate_y + 0.5 - 120.0) <= 6.0);
    // The test can be switched off; a click is always trusted.
    SunSettings lenient;
    lenient.min_falloff = -1.0;
    REQUIRE(detect_sun(glint, sky, lenient, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    SunSettings click;
    click.mode = SunMode::click;
    click.click_x = 200;
    click.click_y = 120;
    REQUIRE(detect_sun(glint, sky, click, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(o.falloff == 1.0);
}

TEST_CASE("automatic detection: a glowing bright core whose red channel never clips is no sun", "[analysis][sun]") {
    // The same glowing disc three times: white and clipped (the sun), warm with red clipped
    // and blue at 0.86 (a low sun), and bluish white with blue clipped but red at 0.95 (the
    // brightest part of a cumulus lit by the blue sky): only the last is rejected.
    const ImageF sun = sky_with_sun(400, 300, 200.0, 120.0, 10.0);
    ImageF warm = sun, cloud = sun;
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x) {
            if (std::hypot(x + 0.5 - 200.0, y + 0.5 - 120.0) > 10.0) continue;
            float* w = warm.pixel(x, y);
            w[0] = 1.0f; w[1] = 0.97f; w[2] = 0.86f;
            float* c = cloud.pixel(x, y);
            c[0] = 0.95f; c[1] = 0.96f; c[2] = 1.0f;
        }
    const ImageF sky(400, 300, 1, 1.0f);
    SunObservation o;
    ImageF mask;
    REQUIRE(detect_sun(sun, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    REQUIRE(detect_sun(warm, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(o.x == Approx(200.0).margin(1.0));
    REQUIRE(detect_sun(cloud, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(!o.present);
    CHECK(o.confidence >= 0.5);  // its shape is a sun's, and it glows
    CHECK(o.falloff >= 0.1);
    for (float v : mask.data()) REQUIRE(v == 0.0f);
    // With a clip level under its red (0.95) it counts as clipped and is the sun.
    SunSettings low_clip;
    low_clip.clip_level = 0.94;
    REQUIRE(detect_sun(cloud, sky, low_clip, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    // A click takes it all the same.
    SunSettings click;
    click.mode = SunMode::click;
    click.click_x = 200;
    click.click_y = 120;
    REQUIRE(detect_sun(cloud, sky, click, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
}

TEST_CASE("automatic detection: a bright patch of haze without the sun's warm aureole is no sun", "[analysis][sun]") {
    // A hazy sky (0.60, 0.58, 0.56) brightened around a plateau of radius 12 px by a factor
    // 1 + k exp(-(d - 12) / 30): red clips on the plateau, green and blue do not (no white
    // core), and the sky's luminance falls by some 0.2 from 1.5 to 4 radii. With the same k
    // in every channel the patch keeps the haze's colour (a brighter patch of haze, or of a
    // cloud lit from elsewhere); with k smaller in blue it is the sun's light, warmer than
    // the sky's, scattered forward around the sun (its aureole). Only the second is a sun.
    const auto haze = [](double k_blue) {
        ImageF img(400, 300, 3);
        const double base[3] = {0.60, 0.58, 0.56}, k[3] = {0.717, 0.70, k_blue};
        for (int y = 0; y < 300; ++y)
            for (int x = 0; x < 400; ++x) {
                Rng rng(hash_key(5, StageId::test, x, y, 0, 0));
                const double n = (rng.uniform_double() - 0.5) * 4.0 / 255.0;
                const double d = std::hypot(x + 0.5 - 200.0, y + 0.5 - 110.0);
                const double g = std::exp(-std::max(0.0, d - 12.0) / 30.0);
                for (int c = 0; c < 3; ++c)
                    img.pixel(x, y)[c] = float(std::clamp(base[c] * (1.0 + k[c] * g) + (d > 12.0 ? n : 0.0), 0.0, 1.0));
            }
        return img;
    };
    const ImageF sky(400, 300, 1, 1.0f);
    SunObservation o;
    ImageF mask;
    REQUIRE(detect_sun(haze(0.5), sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(o.x == Approx(200.0).margin(2.0));
    CHECK(o.aureole_drop >= 0.15);
    CHECK(o.aureole_warming >= 0.02);
    const ImageF neutral = haze(0.717);
    REQUIRE(detect_sun(neutral, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(!o.present);
    CHECK(o.confidence >= 0.5);  // its shape is a sun's, it glows, and its red clips
    CHECK(o.falloff >= 0.1);
    for (float v : mask.data()) REQUIRE(v == 0.0f);
    // Without the warming condition it is taken for the sun.
    SunSettings any_colour;
    any_colour.min_aureole_warming = -1.0;
    REQUIRE(detect_sun(neutral, sky, any_colour, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
    CHECK(std::abs(o.aureole_warming) < 0.01);
    // A white core (all three channels clipped) that is round and clear of the frame is the
    // sun's disc, whatever the colour around it (an over-exposed clear sky's sun).
    ImageF disc = neutral;
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x)
            if (std::hypot(x + 0.5 - 200.0, y + 0.5 - 110.0) <= 10.0)
                for (int c = 0; c < 3; ++c) disc.pixel(x, y)[c] = 1.0f;
    REQUIRE(detect_sun(disc, sky, SunSettings{}, ExecContext(), o, mask).is_ok());
    CHECK(o.present);
}

TEST_CASE("bad clicks: outside the image, or far from any bright blob", "[analysis][sun][bad]") {
    const ImageF img = sky_with_sun(400, 300, 100.0, 100.0, 10.0);
    SunObservation o;
    ImageF mask;
    SunSettings s;
    s.mode = SunMode::click;
    for (const auto& [x, y] : {std::pair{-1.0, 10.0}, {400.0, 10.0}, {10.0, 300.0}, {NAN, 5.0}}) {
        s.click_x = x;
        s.click_y = y;
        const Status st = detect_sun(img, ImageF(), s, ExecContext(), o, mask);
        CHECK(st.code() == StatusCode::invalid_argument);
        CHECK(st.message().find("outside") != std::string::npos);
    }
    s.click_x = 350;
    s.click_y = 250;
    const Status far = detect_sun(img, ImageF(), s, ExecContext(), o, mask);
    CHECK(far.code() == StatusCode::invalid_argument);
    CHECK(far.message().find("no bright sun") != std::string::npos);
}
