// Header information: EXIF camera data, 35 mm equivalent, field of view and GPS.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include <sunshift/io/image_info.h>

#include "support/test_env.h"

using namespace sunshift;

TEST_CASE("vfov_from_35mm: a full frame at 24 mm height has vfov 2 atan(12/f)", "[io][info]") {
    // A 3:2 image spans the full 36 x 24 mm frame, so its height is 24 mm.
    CHECK(io::vfov_from_35mm(50.0, 3000, 2000) ==
          Approx(2.0 * std::atan(12.0 / 50.0) * 180.0 / std::numbers::pi).epsilon(1e-9));
    // A square image spans 43.27 / sqrt(2) = 30.6 mm.
    CHECK(io::vfov_from_35mm(30.0, 1000, 1000) ==
          Approx(2.0 * std::atan(std::hypot(36.0, 24.0) / std::sqrt(2.0) / 60.0) * 180.0 /
                 std::numbers::pi));
}

TEST_CASE("EXIF of real photos: camera, date and focal length", "[io][info][photos]") {
    io::ImageInfo info;
    // Pentax K-7, FocalLengthIn35mmFilm = 30 recorded by the camera.
    REQUIRE(io::read_info(test::photo("sunset_sun_behind_ridge_clouds_01.jpg").string(), info).is_ok());
    CHECK(info.camera_make == "PENTAX");
    CHECK(info.camera_model == "PENTAX K-7");
    CHECK(info.datetime_original == "2014:11:18 17:43:55");
    CHECK(info.offset_time_original.empty());  // this camera wrote no zone
    CHECK(*info.focal_length_mm == Approx(20.0));
    CHECK(*info.focal_length_35mm == Approx(30.0));
    CHECK(info.focal_length_35mm_source == "exif");
    CHECK(*info.vfov_deg == Approx(io::vfov_from_35mm(30.0, 2400, 1594)));

    // Canon 400D at 18 mm: sensor from FocalPlane resolution 4433.3 x 4453.61 px/inch over
    // 3888 x 2592 px = 22.28 x 14.78 mm, crop 43.27 / 26.73 = 1.619, so 29.1 mm equivalent.
    REQUIRE(io::read_info(test::photo("overcast_storm_road_01.jpg").string(), info).is_ok());
    CHECK(info.focal_length_35mm_source == "sensor");
    CHECK(*info.focal_length_35mm == Approx(29.14).margin(0.05));
    CHECK(info.datetime_original == "2008:04:20 19:12:06");
    CHECK(info.orientation == 1);

    // Olympus with a focal length but no sensor size: no 35 mm equivalent is invented.
    REQUIRE(io::read_info(test::photo("fog_dusk_lake_01.jpg").string(), info).is_ok());
    CHECK(*info.focal_length_mm == Approx(14.0));
    CHECK_FALSE(info.focal_length_35mm.has_value());
    CHECK_FALSE(info.vfov_deg.has_value());

    // A file without EXIF.
    REQUIRE(io::read_info(test::photo("cumulus_sea_palm_island_01.png").string(), info).is_ok());
    CHECK(info.width == 768);
    CHECK(info.height == 512);
    CHECK(info.datetime_original.empty());
    CHECK_FALSE(info.focal_length_mm.has_value());
    CHECK_FALSE(info.gps.has_value());
}

TEST_CASE("GPS coordinates with S/W references come out negative", "[io][info]") {
    test::TempDir dir;
    const std::string path = (dir / "gps.jpg").string();
    OIIO::ImageSpec spec(8, 8, 3, OIIO::TypeDesc::UINT8);
    const float lat[3] = {33.0f, 51.0f, 36.0f};   // 33 deg 51' 36" S  = -33.86
    const float lon[3] = {151.0f, 12.0f, 36.0f};  // 151 deg 12' 36" E = 151.21
    spec.attribute("GPS:Latitude", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), lat);
    spec.attribute("GPS:LatitudeRef", "S");
    spec.attribute("GPS:Longitude", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), lon);
    spec.attribute("GPS:LongitudeRef", "E");
    spec.attribute("GPS:Altitude", 58.0f);
    spec.attribute("Exif:FocalLength", 24.0f);
    spec.attribute("Exif:FocalLengthIn35mmFilm", 36);
    spec.attribute("Exif:DateTimeOriginal", "2026:06:21 12:00:00");
    spec.attribute("Exif:OffsetTimeOriginal", "+10:00");
    std::vector<unsigned char> px(8 * 8 * 3, 128);
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out->open(path, spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    REQUIRE(out->close());

    io::ImageInfo info;
    REQUIRE(io::read_info(path, info).is_ok());
    REQUIRE(info.gps.has_value());
    CHECK(info.gps->latitude_deg == Approx(-(33.0 + 51.0 / 60 + 36.0 / 3600)).margin(1e-4));
    CHECK(info.gps->longitude_deg == Approx(151.0 + 12.0 / 60 + 36.0 / 3600).margin(1e-4));
    CHECK(*info.gps->altitude_m == Approx(58.0));
    CHECK(*info.focal_length_35mm == 36.0);
    CHECK(info.datetime_original == "2026:06:21 12:00:00");
    CHECK(info.offset_time_original == "+10:00");

    // The JSON form carries the same values.
    const auto j = nlohmann::json::parse(io::to_json(info));
    CHECK(j["gps"]["latitude_deg"].get<double>() == Approx(info.gps->latitude_deg));
    CHECK(j["width"] == 8);
    CHECK(j["transfer"] == "sRGB");
    CHECK(j["focal_length_35mm_source"] == "exif");
    CHECK(j["offset_time_original"] == "+10:00");
}
