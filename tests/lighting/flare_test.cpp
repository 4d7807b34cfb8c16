// The lens flare: none for a hidden sun, more for more of it, faded off the frame, deterministic.
#include <algorithm>

#include <catch2/catch.hpp>

#include <sunshift/lighting/flare.h>

using namespace sunshift;
using namespace sunshift::lighting;

namespace {
double added_light(double visible, double sun_x = 100, double sun_y = 70, int threads = 2) {
    ImageF img(320, 240, 3, 0.1f);
    FlareInput in;
    in.sun_x = sun_x;
    in.sun_y = sun_y;
    in.visible = visible;
    (void)add_flare(img, in, FlareSettings{}, ExecContext(ExecSettings{threads, 64, 0}));
    double sum = 0;
    for (float v : img.data()) sum += double(v) - double(0.1f);
    return sum;
}
}  // namespace

TEST_CASE("lens flare: zero when the sun is hidden, monotonic in its visible fraction", "[lighting][flare]") {
    CHECK(added_light(0.0) == 0.0);
    double prev = 0.0;
    for (double v : {0.1, 0.3, 0.6, 1.0}) {
        const double a = added_light(v);
        INFO("visible " << v);
        CHECK(a > prev);
        prev = a;
    }
    // Off the frame it fades: a sun a frame height outside gives far less than one inside.
    CHECK(added_light(1.0, -240, 70) < 0.2 * added_light(1.0));
    // The weight: strength x visible x brightness x the fade.
    FlareInput in;
    in.sun_x = 100;
    in.sun_y = 70;
    in.visible = 0.5;
    in.brightness = 0.8;
    FlareSettings s;
    s.strength = 2.0;
    CHECK(flare_weight(in, s, 320, 240) == Approx(0.8));
    // Nothing drawn for strength 0 or a fully dark sun.
    s.strength = 0.0;
    ImageF img(32, 24, 3, 0.5f);
    CHECK(add_flare(img, in, s, ExecContext()) == 0.0);
    for (float v : img.data()) CHECK(v == 0.5f);
}

TEST_CASE("lens flare: the same bits for any thread count, and never past white", "[lighting][flare][determinism]") {
    ImageF a(320, 240, 3, 0.95f), b(320, 240, 3, 0.95f);
    FlareInput in;
    in.sun_x = 200;
    in.sun_y = 60;
    FlareSettings s;
    s.strength = 10.0;
    (void)add_flare(a, in, s, ExecContext(ExecSettings{1, 64, 0}));
    (void)add_flare(b, in, s, ExecContext(ExecSettings{2, 16, 0}));
    CHECK(std::equal(a.data().begin(), a.data().end(), b.data().begin()));
    float hi = 0;
    for (float v : a.data()) hi = std::max(hi, v);
    CHECK(hi <= 1.0f + 1e-6f);
    CHECK(hi > 0.96f);
}

TEST_CASE("lens flare: bad settings refused", "[lighting][flare][bad]") {
    LightingSettings l;
    CHECK(validate(l).is_ok());
    l.lens.blades = 2;
    CHECK(validate(l).code() == StatusCode::invalid_argument);
    l.lens.blades = 6;
    l.lens.strength = -1;
    CHECK(validate(l).code() == StatusCode::invalid_argument);
    l.lens.strength = 1;
    l.shadow.map_size = 10;
    CHECK(validate(l).code() == StatusCode::invalid_argument);
    l.shadow.map_size = 2048;
    l.shaft.max_loss = 1.0;
    CHECK(validate(l).code() == StatusCode::invalid_argument);
}
