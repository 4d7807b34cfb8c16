// The ONNX depth path through OpenCV's dnn module, with a tiny model the test builds: one
// 1x1 convolution averaging R, G and B (a stand-in "inverse depth" network). The ONNX
// protobuf is encoded by hand (wire format: varint keys field << 3 | type).
#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <string>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>

#include "support/test_env.h"

using namespace sunshift;
using namespace sunshift::analysis;

namespace {

std::string varint(std::uint64_t v) {
    std::string s;
    do {
        std::uint8_t b = v & 0x7f;
        v >>= 7;
        if (v) b |= 0x80;
        s.push_back(char(b));
    } while (v);
    return s;
}
std::string key(int field, int type) { return varint(std::uint64_t(field) << 3 | std::uint64_t(type)); }
std::string num(int field, std::uint64_t v) { return key(field, 0) + varint(v); }
std::string bytes(int field, const std::string& b) { return key(field, 2) + varint(b.size()) + b; }

// ValueInfoProto of a float tensor with a fixed shape.
std::string value_info(const std::string& name, std::initializer_list<int> dims) {
    std::string shape;
    for (int d : dims) shape += bytes(1, num(1, std::uint64_t(d)));    // Dimension.dim_value
    const std::string tensor = num(1, 1) + bytes(2, shape);              // elem_type FLOAT, shape
    return bytes(1, name) + bytes(2, bytes(1, tensor));                  // name, TypeProto.tensor_type
}

std::string tiny_depth_model(int size) {
    std::string weights(3 * sizeof(float), '\0');
    const float w[3] = {1.0f / 3, 1.0f / 3, 1.0f / 3};
    std::memcpy(weights.data(), w, sizeof w);
    const std::string init = num(1, 1) + num(1, 3) + num(1, 1) + num(1, 1) +  // dims 1,3,1,1
                             num(2, 1) + bytes(8, "W") + bytes(9, weights);   // FLOAT, name, raw
    const std::string attr = bytes(1, "kernel_shape") + num(20, 7) + num(8, 1) + num(8, 1);
    const std::string node = bytes(1, "input") + bytes(1, "W") + bytes(2, "depth") + bytes(3, "conv") +
                             bytes(4, "Conv") + bytes(5, attr);
    const std::string graph = bytes(1, node) + bytes(2, "tiny") + bytes(5, init) +
                              bytes(11, value_info("input", {1, 3, size, size})) +
                              bytes(12, value_info("depth", {1, 1, size, size}));
    return num(1, 7) + bytes(7, graph) + bytes(8, num(2, 11));  // ir_version, graph, opset 11
}

}  // namespace

TEST_CASE("an ONNX depth model runs through OpenCV dnn: a broken model is refused", "[analysis][depth]") {
    test::TempDir tmp;
    {
        std::ofstream out(tmp / "tiny.onnx", std::ios::binary);
        out << tiny_depth_model(32);
    }
    io::LoadedImage img;
    REQUIRE(io::read_image(test::photo("cumulus_sea_palm_island_01.png").string(), img).is_ok());
    AnalysisSettings s;
    s.depth.source = DepthSource::model;
    s.depth.kind = DepthKind::inverse;
    s.depth.model = (tmp / "tiny.onnx").string();
    s.depth.model_input = 32;
    Scene sc;
    const Status st = analyze(img.rgb, img.info, s, ExecContext(), sc);
    INFO(st.message());
    REQUIRE(st.is_ok());
    CHECK(sc.depth_info.source == "model");
    CHECK(sc.depth_info.near_m > 0.0);
    CHECK(sc.depth_info.far_m >= sc.depth_info.near_m);
    // Inverse depth = mean display RGB, scaled so the frame's largest (its brightest pixel, a
    // sunlit cumulus top) is at 2 m: the foreground's nearest (its brightest, the island's
    // beach and the sea's glints, about two thirds as bright) lies a little farther.
    CHECK(sc.depth_info.near_m >= 2.0);
    CHECK(sc.depth_info.near_m <= 5.0);

    {
        std::ofstream out(tmp / "broken.onnx", std::ios::binary);
        out << "not a model";
    }
    s.depth.model = (tmp / "broken.onnx").string();
    const Status bad = analyze(img.rgb, img.info, s, ExecContext(), sc);
    CHECK(bad.code() == StatusCode::bad_input);
    CHECK(bad.message().find("ONNX") != std::string::npos);
}
