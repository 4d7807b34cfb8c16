// Bad input to the reader: each case is refused with bad_input and a message naming the
// file and the problem, before (or instead of) decoding.
#include <catch2/catch.hpp>

#include <fstream>

#include <sunshift/io/image_io.h>

#include "support/bad_files.h"
#include "support/test_env.h"

using namespace sunshift;

namespace {
Status read(const std::filesystem::path& p, io::ReadSettings rs = {}) {
    io::LoadedImage img;
    return io::read_image(p.string(), img, rs);
}
bool mentions(const Status& s, const std::string& what) {
    return s.message().find(what) != std::string::npos;
}
}  // namespace

TEST_CASE("missing file, folder, empty file and non-image are bad input", "[io][bad]") {
    test::TempDir dir;
    Status s = read(dir / "missing.jpg");
    CHECK(s.code() == StatusCode::bad_input);
    CHECK(mentions(s, "missing.jpg: no such file"));
    CHECK(read(dir.path()).code() == StatusCode::bad_input);
    std::ofstream(dir / "empty.png").close();
    CHECK(mentions(read(dir / "empty.png"), "empty file"));
    std::ofstream(dir / "text.jpg") << "this is not a JPEG";
    s = read(dir / "text.jpg");
    CHECK(s.code() == StatusCode::bad_input);
    CHECK(mentions(s, "text.jpg: not a readable image"));
}

TEST_CASE("truncated JPEG, PNG and EXR files are refused", "[io][bad]") {
    test::TempDir dir;
    test::write_test_exr(dir / "whole.exr");
    const auto cases = {
        std::pair{test::example_photo(), std::string("t.jpg")},
        std::pair{test::photo("cumulus_sea_palm_island_01.png"), std::string("t.png")},
        std::pair{dir / "whole.exr", std::string("t.exr")},
    };
    for (const auto& [src, name] : cases) {
        for (double fraction : {0.5, 0.95, 0.999}) {
            INFO(name << " cut at " << fraction);
            test::write_truncated(src, dir / name, fraction);
            const Status s = read(dir / name);
            CHECK(s.code() == StatusCode::bad_input);
            CHECK(mentions(s, name));
        }
    }
}

TEST_CASE("zero-size and 1x1 images are refused", "[io][bad]") {
    test::TempDir dir;
    test::write_ppm(dir / "zero.ppm", 0, 0);
    CHECK(read(dir / "zero.ppm").code() == StatusCode::bad_input);
    test::write_ppm(dir / "one.ppm", 1, 1);
    const Status s = read(dir / "one.ppm");
    CHECK(s.code() == StatusCode::bad_input);
    CHECK(mentions(s, "1x1"));
    test::write_ppm(dir / "two.ppm", 2, 2);
    CHECK(read(dir / "two.ppm").is_ok());
}

TEST_CASE("a 100000x100000 header is refused at once, before decoding", "[io][bad]") {
    test::TempDir dir;
    test::write_png_header_only(dir / "bomb.png", 100000, 100000);
    io::ImageInfo info;
    const Status s = io::read_info((dir / "bomb.png").string(), info);
    CHECK(s.code() == StatusCode::bad_input);
    CHECK(mentions(s, "100000x100000"));
    CHECK(mentions(s, "megapixels"));
    CHECK(read(dir / "bomb.png").code() == StatusCode::bad_input);
    // The limit is a setting: a 300 x 300 image is refused below 0.09 megapixels.
    test::write_ppm(dir / "p.ppm", 300, 300);
    io::ReadSettings rs;
    rs.max_megapixels = 0.05;
    CHECK(read(dir / "p.ppm", rs).code() == StatusCode::bad_input);
    rs.max_megapixels = 0.1;
    CHECK(read(dir / "p.ppm", rs).is_ok());
    rs.max_megapixels = -1;
    CHECK(read(dir / "p.ppm", rs).code() == StatusCode::invalid_argument);
}
