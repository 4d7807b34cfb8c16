// `sunshift sequence` as farm jobs: the same frames bit for bit whatever the threads and the
// split into chunks, tasks or Slurm array tasks; --resume after a killed run re-renders only
// what was not complete; a failing frame is reported after the others, with a non-zero exit.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <nlohmann/json.hpp>

#include <sunshift/io/image_io.h>

#include "imaging/filters.h"
#include "render/render_fixture.h"
#include "support/test_env.h"

using namespace sunshift;
namespace fs = std::filesystem;

namespace {

// A 384 x 256 copy of palm island (fast frames), with its sun keys.
std::string small_photo(const test::TempDir& tmp) {
    io::LoadedImage full;
    REQUIRE(io::read_image(test::photo("cumulus_sea_palm_island_01.png").string(), full).is_ok());
    const ImageF small = imaging::downsample(full.rgb, 2, ExecContext());
    const std::string path = (tmp / "small.png").string();
    REQUIRE(io::write_image(path, small, nullptr, io::WriteSettings{}, ExecContext()).is_ok());
    return path;
}

std::string job(const std::string& photo, const std::string& extra) {
    return "sequence " + test::quote(photo) + " --no-sun --key 1:30,-20 --key 12:-1,10 --cache-dir " +
           test::quote(test::output_dir("atmosphere-cache").string()) + " " + extra;
}

ImageF pixels(const fs::path& p) {
    io::LoadedImage img;
    REQUIRE(io::read_image(p.string(), img).is_ok());
    return img.rgb;
}

// The ridge photo (EXIF 2014:11:18 17:43:55, no zone) halved, its EXIF kept; with
// `offset` its OffsetTimeOriginal is set too. Its sun is near (560, 597).
std::string ridge_half(const test::TempDir& tmp, const std::string& name, const std::string& offset) {
    OIIO::ImageBuf in(test::photo("sunset_sun_behind_ridge_clouds_01.jpg").string());
    REQUIRE(in.read(0, 0, true, OIIO::TypeDesc::UINT8));
    OIIO::ImageSpec spec = in.spec();
    const int w = spec.width / 2, h = spec.height / 2;
    OIIO::ImageBuf half = OIIO::ImageBufAlgo::resize(in, "", 0.0f, OIIO::ROI(0, w, 0, h, 0, 1, 0, 3));
    REQUIRE(!half.has_error());
    // The camera's tags (EXIF, GPS, make, model): what the analysis and the calibration read
    // (OpenImageIO 2.4 asserts writing some of this photo's IPTC tags back: left out).
    half.specmod().extra_attribs.clear();
    for (const OIIO::ParamValue& a : spec.extra_attribs) {
        const std::string n = a.name().string();
        if (n.rfind("Exif:", 0) == 0 || n.rfind("exif:", 0) == 0 || n.rfind("GPS:", 0) == 0 || n == "Make" ||
            n == "Model")
            half.specmod().attribute(n, a.type(), a.data());
    }
    if (!offset.empty()) half.specmod().attribute("Exif:OffsetTimeOriginal", offset);
    half.specmod().attribute("Compression", "jpeg:98");
    const std::string path = (tmp / name).string();
    REQUIRE(half.write(path));
    return path;
}

// "camera heading H deg (the photo's sun at SPA's azimuth A, elevation E at capture)".
bool parse_heading(const std::string& err, double& heading, double& spa_azimuth) {
    const auto at = err.find("camera heading ");
    return at != std::string::npos &&
           std::sscanf(err.c_str() + at, "camera heading %lf deg (the photo's sun at SPA's azimuth %lf", &heading,
                       &spa_azimuth) == 2;
}

double frame_attribute(const fs::path& p, const std::string& key) {
    io::ImageInfo info;
    REQUIRE(io::read_info(p.string(), info).is_ok());
    REQUIRE(info.sunshift.count(key) == 1);
    return std::stod(info.sunshift.at(key));
}

}  // namespace

TEST_CASE("sunshift sequence --date: the heading from a real photo's EXIF time and its sun", "[sequence][cli][heading]") {
    test::TempDir tmp;
    const std::string cache = " --cache-dir " + test::quote(test::output_dir("atmosphere-cache").string());
    const std::string look = " --sun 560,597 --clouds off";
    const std::string place = " --lat 42.95 --lon -2.35" + look;
    const std::string day = " --date 2014-11-18 --from 17:43:55 --to 17:43:55 --tz +01:00 --frames 1";
    // EXIF without a zone: the offset must be given.
    const std::string plain = ridge_half(tmp, "plain.jpg", "");
    auto r = test::run_cli("sequence " + test::quote(plain) + day + place + cache + " -o " +
                           test::quote((tmp / "x.#.exr").string()));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("--capture-tz") != std::string::npos);
    // With --capture-tz: the frame at the capture instant has the photo's own sun azimuth.
    r = test::run_cli("sequence " + test::quote(plain) + day + place + cache + " --capture-tz +01:00 -o " +
                      test::quote((tmp / "a.#.exr").string()));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    double heading = 0, spa_az = 0;
    REQUIRE(parse_heading(r.err, heading, spa_az));
    // SPA's azimuth as `sunshift sun` prints it for that instant and place.
    const auto sun = test::run_cli("sun --lat 42.95 --lon -2.35 --at 2014-11-18T17:43:55+01:00 --json");
    REQUIRE(sun.exit_code == 0);
    CHECK(spa_az == Approx(nlohmann::json::parse(sun.out)["azimuth_deg"].get<double>()).margin(0.006));
    // The photo looks south-west at sunset (the sun low in the WSW, a little left of centre).
    CHECK(heading > 240.0);
    CHECK(heading < 255.0);
    // Render at the photo's own sun: the same camera-relative azimuth.
    r = test::run_cli("render " + test::quote(plain) + look + cache + " -o " + test::quote((tmp / "r.exr").string()));
    REQUIRE(r.exit_code == 0);
    CHECK(frame_attribute(tmp / "a.1.exr", "sun_azimuth_deg") ==
          Approx(frame_attribute(tmp / "r.exr", "sun_azimuth_deg")).margin(1e-5));

    // The zone from EXIF OffsetTimeOriginal: the same heading without --capture-tz; a given
    // --capture-tz overrides it (an hour off moves SPA's sun by nearly 10 degrees).
    const std::string zoned = ridge_half(tmp, "zoned.jpg", "+01:00");
    r = test::run_cli("sequence " + test::quote(zoned) + day + place + cache + " -o " +
                      test::quote((tmp / "b.#.exr").string()));
    REQUIRE(r.exit_code == 0);
    double heading2 = 0, spa_az2 = 0;
    REQUIRE(parse_heading(r.err, heading2, spa_az2));
    CHECK(spa_az2 == spa_az);
    CHECK(heading2 == Approx(heading).margin(0.05));
    r = test::run_cli("sequence " + test::quote(zoned) + day + place + cache + " --capture-tz +00:00 -o " +
                      test::quote((tmp / "c.#.exr").string()));
    REQUIRE(r.exit_code == 0);
    REQUIRE(parse_heading(r.err, heading2, spa_az2));
    CHECK(std::abs(spa_az2 - spa_az) > 8.0);
}

TEST_CASE("sunshift sequence: frames bit for bit across threads, chunks, tasks and array tasks", "[sequence][cli][determinism]") {
    test::TempDir tmp;
    const std::string photo = small_photo(tmp);
    fs::create_directories(tmp / "a");
    auto r = test::run_cli(job(photo, "--frames 1-12 --threads 1 -o " + test::quote((tmp / "a" / "f.####.png").string())));
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("12 written") != std::string::npos);
    fs::create_directories(tmp / "b");
    const std::string b = " --frames 1-12 -o " + test::quote((tmp / "b" / "f.####.png").string());
    for (const char* split : {"--threads 2 --chunk 1/3", "--threads 2 --chunk 2/3", "--threads 2 --task-index 2 --task-count 3"}) {
        r = test::run_cli(job(photo, split + b));
        INFO(split << ": " << r.out << r.err);
        REQUIRE(r.exit_code == 0);
        CHECK(r.out.find("4 written") != std::string::npos);
    }
    for (int f = 1; f <= 12; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "f.%04d.png", f);
        INFO("frame " << f);
        CHECK(test::same_bits(pixels(tmp / "a" / name), pixels(tmp / "b" / name)));
    }
    // Slurm's array variables select [ID, ID + STEP - 1]; SLURM_CPUS_PER_TASK sets the threads.
    fs::create_directories(tmp / "c");
    // (run_cli puts the binary first: the environment goes through the shell.)
    const std::string cmd = "cd " + test::quote(tmp.path().string()) + " && SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_STEP=3 "
                            "SLURM_CPUS_PER_TASK=2 " + test::quote(test::cli_path().string()) + " " +
                            job(photo, "--frames 1-12 -o " + test::quote((tmp / "c" / "f.####.png").string())) + " > out.txt 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    for (int f = 1; f <= 12; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "f.%04d.png", f);
        CHECK(fs::exists(tmp / "c" / name) == (f >= 5 && f <= 7));
    }
    CHECK(test::same_bits(pixels(tmp / "a" / "f.0006.png"), pixels(tmp / "c" / "f.0006.png")));
}

TEST_CASE("sunshift sequence: a flag given at its default is the same job, another value another", "[sequence][cli][resume]") {
    test::TempDir tmp;
    const std::string photo = small_photo(tmp);
    const auto job_of = [&](const std::string& extra, const char* name) {
        const fs::path out = tmp / (std::string(name) + ".#.png");
        const auto r = test::run_cli(job(photo, "--frames 1 -q -o " + test::quote(out.string()) + " " + extra));
        REQUIRE(r.exit_code == 0);
        io::ImageInfo info;
        REQUIRE(io::read_info((tmp / (std::string(name) + ".1.png")).string(), info).is_ok());
        return info.sunshift.at("sequence_job");
    };
    const std::string plain = job_of("", "a");
    CHECK(job_of("--ease smooth --exposure 0 --coverage 0.5", "b") == plain);
    CHECK(job_of("--ease linear", "c") != plain);
    CHECK(job_of("--exposure 0.5", "d") != plain);
}

TEST_CASE("sunshift sequence --resume: only frames not complete are rendered again", "[sequence][cli][resume]") {
    test::TempDir tmp;
    const std::string photo = small_photo(tmp);
    fs::create_directories(tmp / "s");
    const std::string out = " -o " + test::quote((tmp / "s" / "f.####.png").string());
    // A run killed mid-sequence: SIGKILL once its third frame is written (polled, not after
    // a fixed time: under a sanitizer on a loaded machine three seconds may not see two
    // frames), or after two minutes whatever it wrote.
    const std::string third = test::quote((tmp / "s" / "f.0003.png").string());
    const std::string killed = "cd " + test::quote(tmp.path().string()) + " && { " +
                               test::quote(test::cli_path().string()) + " " +
                               job(photo, "--frames 1-60 --threads 1" + out) + " >/dev/null 2>&1 & pid=$!; " +
                               "i=0; while [ ! -e " + third + " ] && [ $i -lt 1200 ] && kill -0 $pid 2>/dev/null; " +
                               "do sleep 0.1; i=$((i+1)); done; kill -KILL $pid 2>/dev/null; wait $pid; } >/dev/null 2>&1";
    (void)std::system(killed.c_str());
    int before = 0;
    for (int f = 1; f <= 60; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "f.%04d.png", f);
        before += fs::exists(tmp / "s" / name);
    }
    INFO(before << " frames complete when killed");
    REQUIRE(before >= 3);
    REQUIRE(before < 60);
    // A truncated frame (as a copy cut short on a shared disk) and a missing one besides.
    {
        std::ifstream in(tmp / "s" / "f.0002.png", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream cut(tmp / "s" / "f.0002.png", std::ios::binary | std::ios::trunc);
        cut << bytes.substr(0, bytes.size() / 2);
    }
    const auto kept = fs::last_write_time(tmp / "s" / "f.0001.png");
    auto r = test::run_cli(job(photo, "--frames 1-60 --resume" + out));
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    const int complete_already = before - 1;  // less the truncated one
    CHECK(r.out.find(std::to_string(60 - complete_already) + " written, " + std::to_string(complete_already) +
                     " complete already") != std::string::npos);
    CHECK(fs::last_write_time(tmp / "s" / "f.0001.png") == kept);  // not rendered again
    // Every frame is whole and equal to a clean run's.
    fs::create_directories(tmp / "clean");
    for (const char* frames : {"--frames 1-2", "--frames 21-41:20"}) {
        r = test::run_cli(job(photo, std::string(frames) + " -o " + test::quote((tmp / "clean" / "f.####.png").string())));
        REQUIRE(r.exit_code == 0);
    }
    for (int f : {1, 2, 21, 41}) {
        char name[32];
        std::snprintf(name, sizeof name, "f.%04d.png", f);
        INFO("frame " << f);
        CHECK(test::same_bits(pixels(tmp / "s" / name), pixels(tmp / "clean" / name)));
    }
    // Other flags are another job: its frames are not taken for complete.
    r = test::run_cli(job(photo, "--frames 1-2 --resume --exposure 0.5" + out));
    CHECK(r.out.find("2 written, 0 complete already") != std::string::npos);
}

TEST_CASE("sunshift sequence: a failing frame is reported after the others, exit non-zero", "[sequence][cli][bad]") {
    test::TempDir tmp;
    const std::string photo = small_photo(tmp);
    fs::create_directories(tmp / "s" / "f.0003.png");  // a folder where frame 3's file goes
    auto r = test::run_cli(job(photo, "--frames 1-5 -o " + test::quote((tmp / "s" / "f.####.png").string())));
    INFO(r.out << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.out.find("4 written, 0 complete already, 1 failed") != std::string::npos);
    CHECK(r.err.find("frames failed: 3") != std::string::npos);
    CHECK(fs::exists(tmp / "s" / "f.0005.png"));
    // A frames' folder that cannot be made (its parent is a file): an I/O error before any frame.
    std::ofstream(tmp / "file") << "x";
    r = test::run_cli(job(photo, "--frames 1-2 -o " + test::quote((tmp / "file" / "f.####.png").string())));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("cannot create the frames' folder") != std::string::npos);
    for (const char* bad : {"--frames 5-1", "--chunk 4/3", "--task-index 3 --task-count 3", "--key 1:95,0",
                            "--ease bouncy", "--date 2026-06-21 --from 17:00 --to 20:00 --lat 40 --lon 2"}) {
        INFO(bad);
        r = test::run_cli("sequence " + test::quote(photo) + " --no-sun --key 1:30,-20 --key 12:-1,10 " +
                          (std::string(bad).find("--frames") == std::string::npos ? "--frames 1-3 " : "") + bad +
                          " -o " + test::quote((tmp / "bad.####.png").string()));
        CHECK(r.exit_code == 1);
    }
}

TEST_CASE("sunshift sequence --video and sunshift encode: an H.264 file with every frame", "[sequence][cli][video]") {
    test::TempDir tmp;
    const std::string photo = small_photo(tmp);
    const std::string pattern = (tmp / "v" / "f.####.png").string();  // the folder is made for the frames
    auto r = test::run_cli(job(photo, "--frames 1-6 -o " + test::quote(pattern) + " --video " +
                                          test::quote((tmp / "a.mp4").string()) + " --fps 12"));
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("(6 frames, h264, 12 frames/s)") != std::string::npos);
    r = test::run_cli("encode " + test::quote(pattern) + " " + test::quote((tmp / "b.mkv").string()) + " --codec mpeg4");
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("(6 frames, mpeg4") != std::string::npos);
    for (const char* file : {"a.mp4", "b.mkv"}) {
        cv::VideoCapture cap((tmp / file).string());
        REQUIRE(cap.isOpened());
        int n = 0;
        cv::Mat m;
        double mean_first = -1;
        while (cap.read(m)) {
            CHECK(m.cols == 384);
            CHECK(m.rows == 256);
            if (n == 0) mean_first = cv::mean(m)[0];
            ++n;
        }
        CHECK(n == 6);
        // The first frame, encoded lossily, keeps its mean blue within a few codes.
        io::LoadedImage png;
        REQUIRE(io::read_image((tmp / "v" / "f.0001.png").string(), png).is_ok());
        cv::Mat ref = cv::imread((tmp / "v" / "f.0001.png").string());
        CHECK(std::abs(mean_first - cv::mean(ref)[0]) < 4.0);
    }
    // Bad: a missing frame, an unknown container, no frames at all.
    r = test::run_cli("encode " + test::quote(pattern) + " x.mp4 --frames 1-7");
    CHECK(r.exit_code == 2);
    r = test::run_cli("encode " + test::quote(pattern) + " " + test::quote((tmp / "x.gif").string()));
    CHECK(r.exit_code == 1);
    CHECK(!fs::exists(tmp / "x.gif"));
}
