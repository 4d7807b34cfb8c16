// FrameWriter: writes overlapped with the caller's work give the same files as writing in
// line, outcomes come back in order with their frame numbers, and nothing is left half-done.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <sunshift/io/image_io.h>
#include <sunshift/sequence/frame_writer.h>

#include "support/test_env.h"

using namespace sunshift;
namespace fs = std::filesystem;

namespace {

ImageF gradient(int w, int h, float shift) {
    ImageF img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = float(x + y * c) / float(w + h * 2) * shift;
    return img;
}

std::string bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST_CASE("frame writer: the same bytes as writing in line, outcomes in order", "[sequence][io]") {
    test::TempDir dir;
    const ExecContext ctx(ExecSettings{2, 64, 0});
    const ImageF images[2] = {gradient(97, 61, 0.8f), gradient(97, 61, 1.3f)};  // 1.3: above white
    for (const char* ext : {".png", ".exr"}) {
        INFO(ext);
        sequence::FrameWriter writer(ctx);
        io::WriteSettings ws;
        ws.metadata = {{"frame", "x"}};
        std::vector<int> outcomes;
        for (int f = 1; f <= 4; ++f) {
            const auto prev = writer.write(f, (dir / ("a" + std::to_string(f) + ext)).string(), images[f % 2], ws);
            if (prev) {
                CHECK(prev->status.is_ok());
                outcomes.push_back(prev->frame);
            }
            REQUIRE(io::write_image((dir / ("b" + std::to_string(f) + ext)).string(), images[f % 2], nullptr, ws,
                                    ExecContext(ExecSettings{1, 32, 0}))
                        .is_ok());
        }
        const auto last = writer.wait();
        REQUIRE(last);
        outcomes.push_back(last->frame);
        CHECK(outcomes == std::vector<int>{1, 2, 3, 4});
        CHECK_FALSE(writer.wait());  // nothing in flight any more
        for (int f = 1; f <= 4; ++f)
            CHECK(bytes(dir / ("a" + std::to_string(f) + ext)) == bytes(dir / ("b" + std::to_string(f) + ext)));
    }
}

TEST_CASE("frame writer: a failed write comes back with its frame, the next ones still go", "[sequence][io][bad]") {
    test::TempDir dir;
    const ExecContext ctx;
    const ImageF img = gradient(16, 8, 1.0f);
    fs::create_directories(dir / "f2.png");  // a folder where frame 2's file goes
    {
        sequence::FrameWriter writer(ctx);
        CHECK_FALSE(writer.write(1, (dir / "f1.png").string(), img, {}));
        CHECK(writer.write(2, (dir / "f2.png").string(), img, {})->status.is_ok());
        const auto two = writer.write(3, (dir / "f3.png").string(), img, {});
        REQUIRE(two);
        CHECK(two->frame == 2);
        CHECK(two->status.code() == StatusCode::io_error);
        // Frame 3 is left in flight: the destructor waits for it.
    }
    CHECK(fs::exists(dir / "f3.png"));
    int temps = 0;
    for (const auto& e : fs::directory_iterator(dir.path())) temps += e.path().filename().string().find(".tmp-") != std::string::npos;
    CHECK(temps == 0);
}
