// Frame selection arithmetic, file patterns and the sun's path between keys.
#include <catch2/catch.hpp>

#include <numeric>
#include <set>

#include <sunshift/sequence/frames.h>
#include <sunshift/sequence/path.h>

using namespace sunshift;

TEST_CASE("sequence frames: ranges, chunks and array tasks partition the frames", "[sequence][frames]") {
    sequence::FrameRange r;
    REQUIRE(sequence::parse_frame_range("1-240", r).is_ok());
    const std::vector<int> all = sequence::frames_of(r);
    REQUIRE(all.size() == 240);
    REQUIRE(sequence::parse_frame_range("10-20:3", r).is_ok());
    CHECK(sequence::frames_of(r) == std::vector<int>{10, 13, 16, 19});
    REQUIRE(sequence::parse_frame_range("7", r).is_ok());
    CHECK(sequence::frames_of(r) == std::vector<int>{7});
    for (const char* bad : {"", "5-3", "a-b", "1-", "-4", "1-10:0", "7:2", "1-10:x", "1_10"})
        CHECK(!sequence::parse_frame_range(bad, r).is_ok());
    // Chunks K/N: contiguous, cover every frame once, sizes differ by at most one.
    for (int n : {1, 3, 7, 16, 240, 300}) {
        std::vector<int> joined;
        std::size_t smallest = 1000, largest = 0;
        for (int k = 1; k <= n; ++k) {
            std::vector<int> c;
            REQUIRE(sequence::chunk_of(all, k, n, c).is_ok());
            smallest = std::min(smallest, c.size());
            largest = std::max(largest, c.size());
            joined.insert(joined.end(), c.begin(), c.end());
        }
        CHECK(joined == all);
        CHECK(largest - smallest <= 1);
    }
    std::vector<int> c;
    CHECK(!sequence::chunk_of(all, 0, 4, c).is_ok());
    CHECK(!sequence::chunk_of(all, 5, 4, c).is_ok());
    // Slurm's --array=1-240:10: task IDs 1, 11, ... with step 10 cover every frame once.
    std::vector<int> joined;
    for (int id = 1; id <= 240; id += 10) {
        const auto f = sequence::array_task_frames(all, id, 10);
        CHECK(f.size() == 10);
        joined.insert(joined.end(), f.begin(), f.end());
    }
    CHECK(joined == all);
    CHECK(sequence::array_task_frames(all, 17, 1) == std::vector<int>{17});
}

TEST_CASE("sequence frames: output patterns", "[sequence][frames]") {
    std::string p;
    REQUIRE(sequence::frame_path("out/frame.####.png", 7, p).is_ok());
    CHECK(p == "out/frame.0007.png");
    REQUIRE(sequence::frame_path("f#.exr", 12, p).is_ok());
    CHECK(p == "f12.exr");
    REQUIRE(sequence::frame_path("f_%05d.png", 42, p).is_ok());
    CHECK(p == "f_00042.png");
    REQUIRE(sequence::frame_path("f%d.png", 3, p).is_ok());
    CHECK(p == "f3.png");
    for (const char* bad : {"frame.png", "a##b##.png", "f%s.png", "f%04d_%04d.png", "f#%d.png"})
        CHECK(!sequence::frame_path(bad, 1, p).is_ok());
}

TEST_CASE("sequence path: keys interpolated, eased, held at the ends", "[sequence][path]") {
    sequence::SunPath path;
    sequence::SunKey k;
    REQUIRE(sequence::parse_key("1:30,-20", k).is_ok());
    path.keys.push_back(k);
    REQUIRE(sequence::parse_key("11:10,0", k).is_ok());
    path.keys.push_back(k);
    REQUIRE(sequence::parse_key("21:-2,40", k).is_ok());
    path.keys.push_back(k);
    path.ease = sequence::Ease::linear;
    REQUIRE(sequence::validate(path).is_ok());
    const render::SunSettings base;
    auto s = sequence::sun_at(path, 6, base);
    CHECK(s.placement == render::SunPlacement::angles);
    CHECK(s.elevation_deg == Approx(20.0));
    CHECK(s.azimuth_deg == Approx(-10.0));
    CHECK(sequence::sun_at(path, 16, base).elevation_deg == Approx(4.0));
    CHECK(sequence::sun_at(path, 0, base).elevation_deg == Approx(30.0));   // held before the first key
    CHECK(sequence::sun_at(path, 99, base).azimuth_deg == Approx(40.0));    // and after the last
    CHECK(sequence::sun_at(path, 11, base).elevation_deg == Approx(10.0));  // through the keys
    // Smooth: the same ends and midpoint, slower near the keys.
    path.ease = sequence::Ease::smooth;
    CHECK(sequence::sun_at(path, 6, base).elevation_deg == Approx(20.0));
    CHECK(sequence::sun_at(path, 2, base).elevation_deg > 29.0);  // linear would be 28
    // Image points.
    sequence::SunPath px;
    REQUIRE(sequence::parse_key("1:px:100,50", k).is_ok());
    px.keys.push_back(k);
    REQUIRE(sequence::parse_key("5:px:300,250", k).is_ok());
    px.keys.push_back(k);
    REQUIRE(sequence::validate(px).is_ok());
    s = sequence::sun_at(px, 3, base);
    CHECK(s.placement == render::SunPlacement::pixel);
    CHECK(s.x_px == Approx(200.0));
    // Bad paths.
    for (const char* bad : {"x:1,2", "1:95,0", "1:2", "1:px:3", "-1:10,0"}) CHECK(!sequence::parse_key(bad, k).is_ok());
    sequence::SunPath mixed = px;
    REQUIRE(sequence::parse_key("9:10,0", k).is_ok());
    mixed.keys.push_back(k);
    CHECK(!sequence::validate(mixed).is_ok());
    sequence::SunPath one;
    one.keys.push_back(k);
    CHECK(!sequence::validate(one).is_ok());
}
