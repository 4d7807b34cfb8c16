// Writing: each format round-trips within its precision, carries sunshift metadata, and
// is written atomically (no temporary file left, nothing written on failure).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include <sunshift/core/color.h>
#include <sunshift/core/rng.h>
#include <sunshift/io/image_io.h>
#include <sunshift/version.h>

#include "support/test_env.h"

using namespace sunshift;
namespace fs = std::filesystem;

namespace {

// A linear gradient, with a random per-channel component unless `smooth`: exercises every
// code range.
ImageF test_image(int w = 64, int h = 40, bool smooth = false) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Rng r = rng_for(0, StageId::test, x, y);
            for (int c = 0; c < 3; ++c)
                img.at(x, y, c) = float(x) / (w - 1) * (smooth ? 0.75f : 0.5f + 0.5f * r.uniform()) +
                                  0.001f * c + (smooth ? 0.002f * y : 0.0f);
        }
    return img;
}

// Largest (or, with mean = true, mean) absolute difference, optionally in the sRGB-encoded
// domain where display formats quantise.
double abs_diff(const ImageF& a, const ImageF& b, bool in_srgb, bool mean = false) {
    double m = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        double x = a.data()[i], y = b.data()[i];
        if (in_srgb) {
            x = linear_to_srgb(std::clamp(x, 0.0, 1.0));
            y = linear_to_srgb(std::clamp(y, 0.0, 1.0));
        }
        m = std::max(m, std::abs(x - y));
        sum += std::abs(x - y);
    }
    return mean ? sum / double(a.size()) : m;
}

int temp_files_in(const fs::path& dir) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
    return n;
}

}  // namespace

TEST_CASE("round trips of EXR float (exact) and half, PNG 16 and 8, TIFF 16 and JPEG", "[io][write]") {
    test::TempDir dir;
    const ImageF src = test_image();
    const ImageF smooth = test_image(64, 40, true);
    struct Case { const char* name; io::ExrType exr; int bits; bool srgb_domain; double tol; };
    // Tolerances: half has 11 significant bits (relative 2^-11 ~ 4.9e-4 on values <= 1);
    // 16-bit codes are within 0.5/65535 in the encoded domain; 8-bit within 0.5/255
    // undithered, 1.5/255 dithered. JPEG is tested on the smooth gradient (its chroma
    // subsampling rightly destroys per-pixel colour noise): mean error within 1 code.
    const Case cases[] = {
        {"f.exr", io::ExrType::float32, 8, false, 0.0},
        {"h.exr", io::ExrType::half, 8, false, 5e-4},
        {"p16.png", io::ExrType::half, 16, true, 0.5 / 65535 + 1e-7},
        {"t16.tif", io::ExrType::half, 8, true, 0.5 / 65535 + 1e-7},
        {"p8.png", io::ExrType::half, 8, true, 1.5 / 255},
        {"j.jpg", io::ExrType::half, 8, true, 1.0 / 255},
    };
    for (const Case& c : cases) {
        INFO(c.name);
        io::WriteSettings ws;
        ws.exr_type = c.exr;
        ws.png_bits = c.bits;
        const std::string path = (dir / c.name).string();
        const bool lossy = std::string(c.name) == "j.jpg";
        const ImageF& in = lossy ? smooth : src;
        REQUIRE(io::write_image(path, in, nullptr, ws).is_ok());
        io::LoadedImage back;
        REQUIRE(io::read_image(path, back).is_ok());
        REQUIRE(back.rgb.width() == src.width());
        CHECK(abs_diff(in, back.rgb, c.srgb_domain, lossy) <= c.tol);
    }
    CHECK(temp_files_in(dir.path()) == 0);

    // The JPEG quality setting reaches the encoder: lower quality, smaller file.
    io::WriteSettings q;
    REQUIRE(io::write_image((dir / "q95.jpg").string(), src, nullptr, q).is_ok());
    q.jpeg_quality = 30;
    REQUIRE(io::write_image((dir / "q30.jpg").string(), src, nullptr, q).is_ok());
    CHECK(std::filesystem::file_size(dir / "q30.jpg") <
          std::filesystem::file_size(dir / "q95.jpg") * 0.8);
}

TEST_CASE("undithered 8-bit output reproduces 8-bit input codes exactly", "[io][write]") {
    test::TempDir dir;
    io::LoadedImage in;
    REQUIRE(io::read_image(test::photo("tilted_horizon_uav_clouds_01.jpg").string(), in).is_ok());
    io::WriteSettings ws;
    ws.dither = false;
    const std::string path = (dir / "same.png").string();
    REQUIRE(io::write_image(path, in.rgb, nullptr, ws).is_ok());
    io::LoadedImage back;
    REQUIRE(io::read_image(path, back).is_ok());
    REQUIRE(back.rgb == in.rgb);
}

TEST_CASE("PNG compression settings change the bytes, never the pixels, and bad levels are refused", "[io][write]") {
    test::TempDir dir;
    io::LoadedImage in;
    REQUIRE(io::read_image(test::photo("tilted_horizon_uav_clouds_01.jpg").string(), in).is_ok());
    io::WriteSettings fast;
    fast.png_level = 1;
    fast.png_fast = true;
    REQUIRE(io::write_image((dir / "default.png").string(), in.rgb, nullptr, io::WriteSettings{}).is_ok());
    REQUIRE(io::write_image((dir / "fast.png").string(), in.rgb, nullptr, fast).is_ok());
    io::LoadedImage a, b;
    REQUIRE(io::read_image((dir / "default.png").string(), a).is_ok());
    REQUIRE(io::read_image((dir / "fast.png").string(), b).is_ok());
    CHECK(a.rgb == b.rgb);
    CHECK(fs::file_size(dir / "fast.png") != fs::file_size(dir / "default.png"));
    for (int level : {-1, 10}) {
        io::WriteSettings bad;
        bad.png_level = level;
        CHECK(io::write_image((dir / "bad.png").string(), in.rgb, nullptr, bad).code() == StatusCode::invalid_argument);
    }
    CHECK_FALSE(fs::exists(dir / "bad.png"));
}

TEST_CASE("dither changes codes by at most one and averages out", "[io][write]") {
    test::TempDir dir;
    // A flat value halfway between two codes: dither must split it between them.
    const double code = 100.5 / 255.0;
    ImageF flat(64, 64, 3, float(srgb_to_linear(code)));
    const std::string path = (dir / "d.png").string();
    REQUIRE(io::write_image(path, flat, nullptr, io::WriteSettings{}).is_ok());
    auto in = OIIO::ImageInput::open(path);
    std::vector<unsigned char> px(64 * 64 * 3);
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
    double sum = 0;
    for (unsigned char v : px) {
        REQUIRE((v >= 99 && v <= 102));
        sum += v;
    }
    CHECK(sum / double(px.size()) == Approx(100.5).margin(0.05));
}

TEST_CASE("every format records version, command line and parameters", "[io][write]") {
    test::TempDir dir;
    io::WriteSettings ws;
    ws.command_line = "sunshift convert in.jpg -o out --exposure 1";
    ws.metadata = {{"exposure_ev", "1"}};
    for (const char* name : {"m.exr", "m.png", "m.jpg", "m.tif"}) {
        INFO(name);
        const std::string path = (dir / name).string();
        REQUIRE(io::write_image(path, test_image(16, 16), nullptr, ws).is_ok());
        auto in = OIIO::ImageInput::open(path);
        REQUIRE(in);
        const std::string desc = in->spec().get_string_attribute("ImageDescription");
        CHECK(desc.find(ws.command_line) != std::string::npos);
        CHECK(desc.find(std::string("sunshift ") + kVersion) != std::string::npos);
        CHECK(desc.find("exposure_ev=1") != std::string::npos);
        CHECK(in->spec().get_string_attribute("Software") == std::string("sunshift ") + kVersion);
    }
}

TEST_CASE("alpha round-trips through PNG and EXR: half EXR clamps at 65504", "[io][write]") {
    test::TempDir dir;
    ImageF rgb(4, 4, 3, 0.5f);
    rgb.at(0, 0, 0) = 1e6f;
    ImageF alpha(4, 4, 1, 1.0f);
    alpha.at(1, 1, 0) = 0.0f;
    alpha.at(2, 1, 0) = 0.5f;
    for (const char* name : {"a.png", "a.exr"}) {
        INFO(name);
        const std::string path = (dir / name).string();
        REQUIRE(io::write_image(path, rgb, &alpha, io::WriteSettings{}).is_ok());
        io::LoadedImage back;
        REQUIRE(io::read_image(path, back).is_ok());
        REQUIRE(!back.alpha.empty());
        CHECK(back.alpha.at(1, 1, 0) == 0.0f);
        CHECK(back.alpha.at(2, 1, 0) == Approx(0.5f).margin(1.0 / 255));
        // 8-bit PNG: a code near linear 0.5 is 0.0046 wide and the dither moves it by one
        // (0.497 read back); a half EXR holds 0.5 exactly.
        CHECK(back.rgb.at(3, 3, 1) == Approx(0.5f).margin(std::string(name) == "a.png" ? 0.008 : 1e-6));
        if (std::string(name) == "a.exr") CHECK(back.rgb.at(0, 0, 0) == 65504.0f);
    }
}

TEST_CASE("writing replaces an existing file atomically and fails cleanly", "[io][write]") {
    test::TempDir dir;
    const std::string path = (dir / "x.png").string();
    REQUIRE(io::write_image(path, ImageF(8, 8, 3, 0.0f), nullptr, {}).is_ok());
    REQUIRE(io::write_image(path, ImageF(10, 6, 3, 1.0f), nullptr, {}).is_ok());
    io::ImageInfo info;
    REQUIRE(io::read_info(path, info).is_ok());
    CHECK(info.width == 10);
    CHECK(temp_files_in(dir.path()) == 0);

    // Bad extension or folder: an error, and nothing on disk.
    CHECK(io::write_image((dir / "x.bmpx").string(), ImageF(8, 8, 3), nullptr, {}).code() ==
          StatusCode::bad_input);
    CHECK(io::write_image((dir / "no/such/x.png").string(), ImageF(8, 8, 3), nullptr, {}).code() ==
          StatusCode::io_error);
    CHECK(io::check_output_path((dir / "x.png").string()).is_ok());
    CHECK(io::check_output_path(dir.path().string() + "/").code() == StatusCode::bad_input);
    // A wrong-sized alpha is a programming error, not a file problem.
    ImageF small_alpha(2, 2, 1);
    CHECK(io::write_image((dir / "y.png").string(), ImageF(8, 8, 3), &small_alpha, {}).code() ==
          StatusCode::internal);
    CHECK_FALSE(fs::exists(dir / "y.png"));
    CHECK(temp_files_in(dir.path()) == 0);
    // Settings out of range.
    io::WriteSettings bad;
    bad.png_bits = 12;
    CHECK(io::write_image((dir / "z.png").string(), ImageF(8, 8, 3), nullptr, bad).code() ==
          StatusCode::invalid_argument);
}
