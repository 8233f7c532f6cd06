// The onboard contract's LCM types (msgs/): encode/decode round trips of every type, the
// conversions to and from the library's types, and the checked decoding of hostile bytes.
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "lcm_convert.hpp"
#include "real_cameras.hpp"

using namespace voxplore;
namespace vm = voxplore_msgs;

namespace {

template <class M>
std::vector<std::uint8_t> bytesOf(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

template <class M>
M roundTrip(const M& m) {
  const std::vector<std::uint8_t> b = bytesOf(m);
  M out;
  std::string why;
  EXPECT_TRUE(msgs::decode(b.data(), static_cast<int>(b.size()), &out, &why)) << why;
  return out;
}

void putBigEndian32(std::uint8_t* p, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  p[0] = static_cast<std::uint8_t>(u >> 24);
  p[1] = static_cast<std::uint8_t>(u >> 16);
  p[2] = static_cast<std::uint8_t>(u >> 8);
  p[3] = static_cast<std::uint8_t>(u);
}

msgs::DepthFrame someFrame() {
  msgs::DepthFrame f;
  f.stamp_ns = 1234567890123;
  f.seq = 42;
  f.camera = voxplore::testing::realSenseLike();
  f.camera.width_px = 8;
  f.camera.height_px = 6;
  f.camera.cx_px = 3.7;
  f.camera.cy_px = 2.4;
  f.camera.distortion = BrownConrady{0.1, -0.02, 0.001, -0.0005, 0.003};
  f.depth_m = DepthImage(8, 6);
  for (int v = 0; v < 6; ++v)
    for (int u = 0; u < 8; ++u) f.depth_m.at(u, v) = 0.5f + 0.123f * static_cast<float>(u + 8 * v);
  f.depth_m.at(2, 1) = 0.0f;
  return f;
}

}  // namespace

TEST(Msgs, EveryTypeSurvivesAnEncodeDecodeRoundTrip) {
  vm::vehicle_state_t v;
  v.header = msgs::header(5, 6, "body");
  v.armed = true;
  v.offboard = true;
  v.landed = false;
  v.mode = "OFFBOARD";
  v.battery_voltage_v = 15.2;
  v.battery_fraction = 0.71;
  v.link_ok = true;
  v.link_age_s = 0.02;
  v.link = "mavlink";
  const vm::vehicle_state_t v2 = roundTrip(v);
  EXPECT_EQ(v2.header.stamp_ns, 5);
  EXPECT_EQ(v2.header.seq, 6);
  EXPECT_EQ(v2.header.frame_id, "body");
  EXPECT_EQ(v2.mode, "OFFBOARD");
  EXPECT_EQ(v2.battery_fraction, 0.71);
  EXPECT_EQ(v2.link, "mavlink");
  EXPECT_TRUE(v2.armed && v2.offboard && v2.link_ok && !v2.landed);

  vm::planner_status_t p;
  p.header = msgs::header(1, 2, "world");
  p.planner = "splatplanner";
  p.iteration = 17;
  p.goals = 20;
  p.reachable_frontiers = 3456;
  p.chosen_gain = 1.25;
  p.compute_s = 0.31;
  p.success = true;
  p.exploration_complete = false;
  p.reason = "goal 3: best gain";
  const vm::planner_status_t p2 = roundTrip(p);
  EXPECT_EQ(p2.planner, "splatplanner");
  EXPECT_EQ(p2.iteration, 17);
  EXPECT_EQ(p2.reachable_frontiers, 3456);
  EXPECT_EQ(p2.chosen_gain, 1.25);
  EXPECT_EQ(p2.reason, "goal 3: best gain");

  vm::map_summary_t m;
  m.header = msgs::header(3, 4, "world");
  m.resolution_m = 0.1;
  for (int i = 0; i < 3; ++i) {
    m.box_min_W_m[i] = -10 - i;
    m.box_max_W_m[i] = 10 + i;
  }
  m.explored_m3 = 512.5;
  m.occupied_m3 = 40.25;
  m.frontier_voxels = 9999;
  m.frames_integrated = 1200;
  m.frames_dropped = 3;
  const vm::map_summary_t m2 = roundTrip(m);
  EXPECT_EQ(m2.box_max_W_m[2], 12);
  EXPECT_EQ(m2.explored_m3, 512.5);
  EXPECT_EQ(m2.frames_dropped, 3);

  vm::mission_state_t s;
  s.header = msgs::header(7, 8, "");
  s.state = vm::mission_state_t::EXPLORE;
  s.previous_state = vm::mission_state_t::INIT_SPIN;
  s.state_name = "explore";
  s.reason = "exploring";
  s.transitions = 3;
  s.mission_elapsed_s = 12.5;
  s.time_left_s = 1847.5;
  s.battery_fraction = -1;
  s.overruns = 2;
  s.watchdog_trips = 0;
  const vm::mission_state_t s2 = roundTrip(s);
  EXPECT_EQ(s2.state, vm::mission_state_t::EXPLORE);
  EXPECT_EQ(s2.state_name, "explore");
  EXPECT_EQ(s2.time_left_s, 1847.5);
  EXPECT_EQ(s2.overruns, 2);

  vm::operator_command_t c;
  c.header = msgs::header(9, 10, "");
  c.command_id = 77;
  c.command = vm::operator_command_t::RETURN;
  c.source = "ground station";
  const vm::operator_command_t c2 = roundTrip(c);
  EXPECT_EQ(c2.command_id, 77);
  EXPECT_EQ(c2.command, vm::operator_command_t::RETURN);
  EXPECT_EQ(c2.source, "ground station");

  vm::command_ack_t a;
  a.header = msgs::header(11, 12, "");
  a.command_id = 77;
  a.command = vm::operator_command_t::RETURN;
  a.accepted = false;
  a.result = "landing";
  const vm::command_ack_t a2 = roundTrip(a);
  EXPECT_EQ(a2.command_id, 77);
  EXPECT_FALSE(a2.accepted);
  EXPECT_EQ(a2.result, "landing");

  vm::sim_clock_t k;
  k.header = msgs::header(123456789012345, 13, "");
  k.rate_factor = 0.5;
  const vm::sim_clock_t k2 = roundTrip(k);
  EXPECT_EQ(k2.header.stamp_ns, 123456789012345);
  EXPECT_EQ(k2.header.seq, 13);
  EXPECT_EQ(k2.rate_factor, 0.5);
}

TEST(Msgs, ADepthFrameAndItsCameraCrossTheWireExactly) {
  const msgs::DepthFrame f = someFrame();
  const vm::depth_image_t m = roundTrip(msgs::toMessage(f));
  msgs::DepthFrame g;
  std::string why;
  ASSERT_TRUE(msgs::fromMessage(m, &g, &why)) << why;
  EXPECT_EQ(g.stamp_ns, f.stamp_ns);
  EXPECT_EQ(g.seq, 42);
  EXPECT_EQ(m.header.frame_id, "camera");
  EXPECT_EQ(g.camera.width_px, 8);
  EXPECT_EQ(g.camera.fx_px, f.camera.fx_px);
  EXPECT_EQ(g.camera.cy_px, 2.4);
  EXPECT_EQ(g.camera.distortion.p2, -0.0005);
  EXPECT_EQ(g.camera.d_min_m, f.camera.d_min_m);
  EXPECT_NEAR((g.camera.T_BC.matrix() - f.camera.T_BC.matrix()).norm(), 0.0, 1e-15);
  ASSERT_EQ(g.depth_m.size(), f.depth_m.size());
  EXPECT_EQ(std::memcmp(g.depth_m.data(), f.depth_m.data(), 4 * f.depth_m.size()), 0);  // float32: bit for bit
  // uint16 millimetres: to the nearest millimetre.
  msgs::DepthFrame h;
  ASSERT_TRUE(msgs::fromMessage(roundTrip(msgs::toMessage(f, msgs::DepthEncoding::kUint16, 0.001)), &h, &why)) << why;
  for (std::size_t i = 0; i < f.depth_m.size(); ++i)
    EXPECT_NEAR(h.depth_m.data()[i], std::round(f.depth_m.data()[i] * 1000.0) / 1000.0, 1e-6) << i;
  EXPECT_EQ(h.depth_m.at(2, 1), 0.0f);
}

TEST(Msgs, NonFiniteDepthReadingsArriveAsNoMeasurement) {
  msgs::DepthFrame f = someFrame();
  f.depth_m.at(0, 0) = NAN;
  f.depth_m.at(1, 0) = INFINITY;
  f.depth_m.at(3, 0) = -2.0f;
  msgs::DepthFrame g;
  std::string why;
  ASSERT_TRUE(msgs::fromMessage(msgs::toMessage(f), &g, &why)) << why;
  EXPECT_EQ(g.depth_m.at(0, 0), 0.0f);
  EXPECT_EQ(g.depth_m.at(1, 0), 0.0f);
  EXPECT_EQ(g.depth_m.at(3, 0), 0.0f);
  EXPECT_EQ(g.depth_m.at(4, 0), f.depth_m.at(4, 0));
}

TEST(Msgs, MeaninglessDepthMessagesAreRefusedWithTheReason) {
  const vm::depth_image_t good = msgs::toMessage(someFrame());
  msgs::DepthFrame g;
  std::string why;
  vm::depth_image_t m = good;
  m.data.pop_back();
  m.data_size -= 1;
  EXPECT_FALSE(msgs::fromMessage(m, &g, &why));
  EXPECT_EQ(why, "depth image: 191 bytes of samples, 8 x 6 x 4 = 192 expected");
  m = good;
  m.encoding = 9;
  EXPECT_FALSE(msgs::fromMessage(m, &g, &why));
  EXPECT_EQ(why, "depth image: unknown encoding 9 (1 = uint16, 2 = float32)");
  m = good;
  m.width = 100000;
  m.height = 1000;
  EXPECT_FALSE(msgs::fromMessage(m, &g, &why));
  EXPECT_NE(why.find("100000 x 1000 pixels"), std::string::npos) << why;
  m = good;
  m.q_BC[0] = 2.0;
  EXPECT_FALSE(msgs::fromMessage(m, &g, &why));
  EXPECT_EQ(why, "depth image: q_BC is not a unit quaternion (norm off by more than 1e-3)");
  m = good;
  m.fx = -5;
  EXPECT_FALSE(msgs::fromMessage(m, &g, &why));
  EXPECT_NE(why.find("fx_px"), std::string::npos) << why;
  m = good;
  m.encoding = vm::depth_image_t::ENCODING_UINT16;
  m.data.resize(96);
  m.data_size = 96;
  m.depth_scale_m = 0.0;
  EXPECT_FALSE(msgs::fromMessage(m, &g, &why));
  EXPECT_NE(why.find("depth_scale_m"), std::string::npos) << why;
}

TEST(Msgs, HostileBytesAreRefusedBeforeAnythingIsAllocated) {
  const std::vector<std::uint8_t> good = bytesOf(msgs::toMessage(someFrame()));
  vm::depth_image_t m;
  std::string why;
  // The sample count claims 2 GB: refused from the count, not by allocating it.
  std::vector<std::uint8_t> b = good;
  const std::size_t count_at = b.size() - 192 - 4;
  putBigEndian32(b.data() + count_at, 2147483647);
  EXPECT_FALSE(msgs::decode(b.data(), static_cast<int>(b.size()), &m, &why));
  EXPECT_EQ(why, "depth_image_t: the message claims 2147483647 sample bytes, 192 follow");
  putBigEndian32(b.data() + count_at, -8);
  EXPECT_FALSE(msgs::decode(b.data(), static_cast<int>(b.size()), &m, &why));
  // The frame id's length: zero, negative and too long.
  for (std::int32_t len : {0, -100, 100000, INT32_MIN}) {
    b = good;
    putBigEndian32(b.data() + 24, len);
    EXPECT_FALSE(msgs::decode(b.data(), static_cast<int>(b.size()), &m, &why)) << len;
    EXPECT_EQ(why.rfind("depth_image_t: a string length " + std::to_string(len) + " does not fit", 0), 0u) << why;
  }
  // Every truncation, and trailing bytes.
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_FALSE(msgs::decode(good.data(), static_cast<int>(n), &m, &why)) << n;
  b = good;
  b.push_back(0);
  EXPECT_FALSE(msgs::decode(b.data(), static_cast<int>(b.size()), &m, &why));
  // Another type's bytes.
  const std::vector<std::uint8_t> odo = bytesOf(msgs::toMessage(msgs::Odometry{}));
  EXPECT_FALSE(msgs::decode(odo.data(), static_cast<int>(odo.size()), &m, &why));
  EXPECT_NE(why.find("do not decode"), std::string::npos) << why;
  // A string length of 0 or less in a type without a pre-check: the decoder's throw is caught.
  vm::command_ack_t ack;
  ack.header = msgs::header(1, 2, "x");
  ack.command_id = 1;
  ack.command = 1;
  ack.accepted = true;
  ack.result = "ok";
  std::vector<std::uint8_t> ab = bytesOf(ack);
  vm::command_ack_t back;
  ASSERT_TRUE(msgs::decode(ab.data(), static_cast<int>(ab.size()), &back, &why)) << why;
  putBigEndian32(ab.data() + 24, 0);
  EXPECT_FALSE(msgs::decode(ab.data(), static_cast<int>(ab.size()), &back, &why));
  putBigEndian32(ab.data() + 24, -7);
  EXPECT_FALSE(msgs::decode(ab.data(), static_cast<int>(ab.size()), &back, &why));
  // A length of INT32_MIN (the generated decoder would overflow computing length − 1), in
  // the header of every other type and in a later string.
  const auto hostile = [&](auto message) {
    std::vector<std::uint8_t> h = bytesOf(message);
    putBigEndian32(h.data() + 24, INT32_MIN);
    decltype(message) out;
    std::string w;
    EXPECT_FALSE(msgs::decode(h.data(), static_cast<int>(h.size()), &out, &w));
    EXPECT_NE(w.find("a string length -2147483648 does not fit"), std::string::npos) << w;
  };
  hostile(msgs::toMessage(msgs::Odometry{}));
  hostile(msgs::toMessage(msgs::Reference{}));
  hostile(vm::vehicle_state_t{});
  hostile(vm::planner_status_t{});
  hostile(vm::map_summary_t{});
  hostile(vm::mission_state_t{});
  hostile(vm::operator_command_t{});
  hostile(ack);
  std::vector<std::uint8_t> late = bytesOf(ack);
  putBigEndian32(late.data() + late.size() - 4 - 3, INT32_MIN);  // the result string "ok" + NUL
  EXPECT_FALSE(msgs::decode(late.data(), static_cast<int>(late.size()), &back, &why));
  EXPECT_FALSE(msgs::decode(nullptr, 0, &back, &why));
}

TEST(Msgs, OdometryAndReferencesConvertBothWays) {
  msgs::Odometry o;
  o.stamp_ns = 99;
  o.seq = 3;
  o.T_WB = bodyPose(Vec3(1, -2, 0.5), 2.5, 0.1, -0.05);
  o.v_W = Vec3(0.3, 0.2, -0.1);
  o.omega_B = Vec3(0.01, 0.02, 0.5);
  const vm::odometry_t om = roundTrip(msgs::toMessage(o));
  EXPECT_EQ(om.header.frame_id, "world");
  EXPECT_EQ(om.child_frame_id, "body");
  EXPECT_GE(om.q_WB[0], 0.0);
  msgs::Odometry o2;
  std::string why;
  ASSERT_TRUE(msgs::fromMessage(om, &o2, &why)) << why;
  EXPECT_EQ(o2.stamp_ns, 99);
  EXPECT_NEAR((o2.T_WB.matrix() - o.T_WB.matrix()).norm(), 0.0, 1e-15);
  EXPECT_EQ(o2.v_W, o.v_W);
  EXPECT_EQ(o2.omega_B, o.omega_B);
  vm::odometry_t bad = om;
  bad.p_W_m[1] = NAN;
  EXPECT_FALSE(msgs::fromMessage(bad, &o2, &why));
  EXPECT_EQ(why, "odometry: p_W_m is not finite");
  bad = om;
  bad.q_WB[0] += 0.1;
  EXPECT_FALSE(msgs::fromMessage(bad, &o2, &why));

  msgs::Reference r;
  r.stamp_ns = 5;
  r.kind = vm::reference_t::KIND_VELOCITY;
  r.flat.p_W = Vec3(1, 2, 3);
  r.flat.v_W = Vec3(0.5, 0, 0);
  r.flat.yaw_rate_radps = 0.2;
  r.mission_state = "explore";
  msgs::Reference r2;
  ASSERT_TRUE(msgs::fromMessage(roundTrip(msgs::toMessage(r)), &r2, &why)) << why;
  EXPECT_EQ(r2.kind, vm::reference_t::KIND_VELOCITY);
  EXPECT_EQ(r2.flat.p_W, r.flat.p_W);
  EXPECT_EQ(r2.flat.v_W, r.flat.v_W);
  EXPECT_EQ(r2.flat.yaw_rate_radps, 0.2);
  EXPECT_EQ(r2.mission_state, "explore");
  vm::reference_t rm = msgs::toMessage(r);
  rm.kind = 0;
  EXPECT_FALSE(msgs::fromMessage(rm, &r2, &why));
  rm = msgs::toMessage(r);
  rm.yaw_rad = INFINITY;
  EXPECT_FALSE(msgs::fromMessage(rm, &r2, &why));
}
