// The convert pipeline: bit-identical output for any thread count and tile size (it uses a
// reduction, the auto-exposure meter, and randomness, the output dither), goldens, and the
// exposure maths.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>

#include <sunshift/io/image_io.h>
#include <sunshift/post/convert.h>
#include <sunshift/post/exposure.h>

#include "support/image_compare.h"
#include "support/test_env.h"

using namespace sunshift;
namespace fs = std::filesystem;

namespace {
const fs::path kInput = test::golden_dir() / "convert_auto_exposure" / "input" / "sunset_320.png";

std::string bytes_of(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

post::ConvertSettings auto_exposure_settings() {
    post::ConvertSettings s;
    s.exposure.auto_exposure = true;
    s.exposure.exposure_ev = 0.5;
    return s;  // 8-bit PNG output, dithered
}
}  // namespace

TEST_CASE("convert is bit-identical for threads 1/2/3 and tile sizes 16/64/37",
          "[pipeline][determinism]") {
    test::TempDir dir;
    const auto settings = auto_exposure_settings();
    std::string reference;
    double reference_ev = 0.0;
    for (int threads : {1, 2, 3}) {
        for (int tile : {16, 64, 37}) {
            INFO("threads " << threads << ", tile " << tile);
            const ExecContext ctx(ExecSettings{threads, tile, 42});
            const fs::path out = dir / ("o_" + std::to_string(threads) + "_" + std::to_string(tile) + ".png");
            post::ConvertReport rep;
            REQUIRE(post::convert(kInput.string(), out.string(), settings, ctx, &rep).is_ok());
            const std::string bytes = bytes_of(out);
            if (reference.empty()) {
                reference = bytes;
                reference_ev = rep.applied_ev;
            }
            REQUIRE(rep.applied_ev == reference_ev);
            REQUIRE(bytes == reference);
        }
    }
    // The seed matters: another seed gives another dither pattern.
    const fs::path other = dir / "seed7.png";
    REQUIRE(post::convert(kInput.string(), other.string(), settings,
                              ExecContext(ExecSettings{2, 64, 7}))
                .is_ok());
    CHECK(bytes_of(other) != reference);
}

TEST_CASE("auto exposure maps the log-average luminance to the key", "[pipeline][post]") {
    io::LoadedImage img;
    REQUIRE(io::read_image(kInput.string(), img).is_ok());
    post::ExposureSettings es;
    es.auto_exposure = true;
    es.key = 0.18;
    const double ev = post::expose(img.rgb, es);
    CHECK(std::isfinite(ev));
    CHECK(post::log_average_luminance(img.rgb) == Approx(0.18).epsilon(1e-3));
    // A constant image of luminance L has log average L (up to delta = 1e-6).
    ImageF flat(50, 20, 3, 0.3f);
    CHECK(post::log_average_luminance(flat) == Approx(0.3).epsilon(1e-5));
    // +1 EV doubles every value.
    post::scale_exposure(flat, 1.0);
    CHECK(flat.at(7, 7, 2) == 0.6f);
    CHECK(post::validate(post::ExposureSettings{40.0, false, 0.18}).code() ==
          StatusCode::invalid_argument);
}

TEST_CASE("golden: convert with auto exposure, 8-bit dithered and EXR half", "[pipeline][golden]") {
    const fs::path dir = test::output_dir("convert_auto_exposure");
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const fs::path png = dir / "auto_exposure.png";
    REQUIRE(post::convert(kInput.string(), png.string(), auto_exposure_settings(), ctx).is_ok());
    auto outcome = test::compare_with_golden("convert_auto_exposure", "auto_exposure.png", png);
    INFO(outcome.report);
    CHECK(outcome.passed);

    post::ConvertSettings hdr;
    hdr.exposure.exposure_ev = -2.0;
    const fs::path exr = dir / "minus2ev.exr";
    REQUIRE(post::convert(kInput.string(), exr.string(), hdr, ctx).is_ok());
    outcome = test::compare_with_golden("convert_auto_exposure", "minus2ev.exr", exr);
    INFO(outcome.report);
    CHECK(outcome.passed);
}

TEST_CASE("the golden harness fails on a real difference and writes the diff", "[golden]") {
    test::TempDir tmp;
    ImageF a(32, 32, 3, 0.5f), b = a;
    for (int y = 0; y < 32; ++y) b.at(5, y, 0) = 0.6f;  // one column brighter
    io::WriteSettings ws;
    ws.dither = false;
    REQUIRE(io::write_image((tmp / "a.png").string(), a, nullptr, ws).is_ok());
    REQUIRE(io::write_image((tmp / "b.png").string(), b, nullptr, ws).is_ok());
    CHECK(test::compare_files(tmp / "a.png", tmp / "a.png").passed);
    const auto outcome = test::compare_files(tmp / "a.png", tmp / "b.png");
    CHECK_FALSE(outcome.passed);
    CHECK(outcome.report.find("max error") != std::string::npos);
}
