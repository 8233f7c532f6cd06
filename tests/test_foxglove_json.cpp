// The Foxglove schemas' JSON: exact text where it is fixed (base64, numbers, strings), and
// every message parsed back by an independent JSON parser with its values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "base64_decode.hpp"
#include "voxplore/viz/foxglove_json.hpp"

using namespace voxplore;
using namespace voxplore::viz;
using nlohmann::json;

namespace {


}  // namespace

TEST(FoxgloveJson, Base64OfTheRfcVectors) {
  // RFC 4648 §10.
  const char* in[] = {"", "f", "fo", "foo", "foob", "fooba", "foobar"};
  const char* out[] = {"", "Zg==", "Zm8=", "Zm9v", "Zm9vYg==", "Zm9vYmE=", "Zm9vYmFy"};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(base64(in[i], std::strlen(in[i])), out[i]);
  const unsigned char bin[] = {0xFF, 0x00, 0xFE};
  EXPECT_EQ(base64(bin, 3), "/wD+");
}

TEST(FoxgloveJson, NumbersAndStrings) {
  std::string o;
  appendNumber(o, 0.1);
  o += ' ';
  appendNumber(o, -0.0);
  o += ' ';
  appendNumber(o, std::nan(""));
  o += ' ';
  appendNumber(o, 1e300 * 1e300);
  o += ' ';
  appendNumber(o, 3.0);
  EXPECT_EQ(o, "0.1 0 0 0 3");
  o.clear();
  appendString(o, std::string("a\"b\\c\nd\x01", 8));
  EXPECT_EQ(o, "\"a\\\"b\\\\c\\nd\\u0001\"");
  EXPECT_EQ(json::parse(o).get<std::string>(), std::string("a\"b\\c\nd\x01", 8));
}

TEST(FoxgloveJson, FrameTransformsCarryTheTransforms) {
  Transform T = Transform::Identity();
  T.translation() = Vec3(1.5, -2.0, 0.25);
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  Transform bad = Transform::Identity();
  bad.translation() = Vec3(std::nan(""), 0, 0);
  const json j = json::parse(frameTransformsJson(12'345'678'901, {{"world", "body", T}, {"body", "camera", bad}}));
  ASSERT_EQ(j["transforms"].size(), 2u);
  const json& a = j["transforms"][0];
  EXPECT_EQ(a["timestamp"]["sec"], 12);
  EXPECT_EQ(a["timestamp"]["nsec"], 345'678'901);
  EXPECT_EQ(a["parent_frame_id"], "world");
  EXPECT_EQ(a["child_frame_id"], "body");
  EXPECT_DOUBLE_EQ(a["translation"]["x"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(a["translation"]["y"].get<double>(), -2.0);
  EXPECT_NEAR(a["rotation"]["z"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(a["rotation"]["w"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(j["transforms"][1]["translation"]["x"], 0) << "NaN is written as 0";
}

TEST(FoxgloveJson, PointCloudPointsDecode) {
  const std::vector<CloudPoint> pts = {{1.0f, 2.0f, 3.0f, 0.5f}, {-1.0f, 0.0f, 7.25f, 1.0f}};
  const json j = json::parse(pointCloudJson(5, "world", pts, "score"));
  EXPECT_EQ(j["frame_id"], "world");
  EXPECT_EQ(j["point_stride"], 16);
  ASSERT_EQ(j["fields"].size(), 4u);
  EXPECT_EQ(j["fields"][3]["name"], "score");
  EXPECT_EQ(j["fields"][3]["offset"], 12);
  EXPECT_EQ(j["fields"][3]["type"], 7);
  const std::string data = voxplore::test::decode64(j["data"].get<std::string>());
  ASSERT_EQ(data.size(), 32u);
  float f[8];
  std::memcpy(f, data.data(), 32);
  EXPECT_EQ(f[2], 3.0f);
  EXPECT_EQ(f[3], 0.5f);
  EXPECT_EQ(f[6], 7.25f);
}

TEST(FoxgloveJson, RawImageRowsAndPixelsInMillimetres) {
  const float px[6] = {0.5f, 1.0f, 1.2344f, std::nanf(""), 0.0f, 99.0f};
  const json j = json::parse(rawImageJson(0, "camera", 3, 2, px));
  EXPECT_EQ(j["width"], 3);
  EXPECT_EQ(j["height"], 2);
  EXPECT_EQ(j["encoding"], "16UC1");
  EXPECT_EQ(j["step"], 6);
  const std::string data = voxplore::test::decode64(j["data"].get<std::string>());
  ASSERT_EQ(data.size(), 12u);
  std::uint16_t back[6];
  std::memcpy(back, data.data(), 12);  // little-endian, as this machine
  EXPECT_EQ(back[0], 500);
  EXPECT_EQ(back[1], 1000);
  EXPECT_EQ(back[2], 1234);
  EXPECT_EQ(back[3], 0) << "NaN: no measurement";
  EXPECT_EQ(back[4], 0);
  EXPECT_EQ(back[5], 65535) << "beyond the range of 16 bits";
}

TEST(FoxgloveJson, SceneUpdateEntitiesAndDeletions) {
  SceneEntity e;
  e.id = "b7";
  e.cubes.push_back(Cube{Vec3(1, 2, 3), Vec3::Constant(0.1), Rgba{1, 0, 0, 1}});
  e.spheres.push_back(Sphere{Vec3(0, 0, 1), 0.4, Rgba{}});
  e.lines.push_back(LineStrip{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)}, 3.0, Rgba{}});
  const json j = json::parse(sceneUpdateJson(1'000'000'000, "world", {"b3"}, {e}));
  ASSERT_EQ(j["deletions"].size(), 1u);
  EXPECT_EQ(j["deletions"][0]["id"], "b3");
  EXPECT_EQ(j["deletions"][0]["type"], 0);
  ASSERT_EQ(j["entities"].size(), 1u);
  const json& en = j["entities"][0];
  EXPECT_EQ(en["id"], "b7");
  EXPECT_EQ(en["frame_id"], "world");
  EXPECT_EQ(en["timestamp"]["sec"], 1);
  EXPECT_DOUBLE_EQ(en["cubes"][0]["pose"]["position"]["z"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(en["cubes"][0]["size"]["x"].get<double>(), 0.1);
  EXPECT_EQ(en["cubes"][0]["color"]["r"], 1);
  EXPECT_DOUBLE_EQ(en["spheres"][0]["size"]["y"].get<double>(), 0.4);
  EXPECT_EQ(en["lines"][0]["type"], 0);
  EXPECT_EQ(en["lines"][0]["points"].size(), 3u);
  for (const char* k : {"arrows", "cylinders", "triangles", "texts", "models", "metadata"}) EXPECT_TRUE(en[k].is_array()) << k;
}

TEST(FoxgloveJson, SchemasAreJsonSchemasOfTheirTitle) {
  for (const char* name : {"foxglove.FrameTransforms", "foxglove.PointCloud", "foxglove.SceneUpdate", "foxglove.RawImage"}) {
    const std::string s = foxgloveJsonSchema(name);
    ASSERT_FALSE(s.empty()) << name;
    const json j = json::parse(s);
    EXPECT_EQ(j["title"], name);
    EXPECT_EQ(j["type"], "object");
    EXPECT_EQ(s.find('$'), std::string::npos) << "every placeholder expanded in " << name;
  }
  EXPECT_EQ(foxgloveJsonSchema("foxglove.Nothing"), "");
  EXPECT_TRUE(json::parse(foxgloveJsonSchema("foxglove.SceneUpdate"))["properties"]["entities"]["items"]["properties"]
                  .contains("cubes"));
}

TEST(FoxgloveJson, ColourMapEnds) {
  const Rgba lo = colorMap(0.0), hi = colorMap(1.0), nan = colorMap(std::nan(""));
  EXPECT_LT(lo.r, lo.b);
  EXPECT_GT(hi.r, hi.b);
  EXPECT_EQ(nan.r, lo.r);
  EXPECT_EQ(colorMap(7.0).r, hi.r);
}
