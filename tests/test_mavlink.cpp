// The MAVLink v2 codec (src/links/mavlink): checksum and SHA-256 known answers, CRC_EXTRA and
// lengths derived from each message's field list against the published values, round trips of
// every message, truncation, and the parser's behaviour on corrupted, split, foreign, unknown,
// v1 and signed frames.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "voxplore/core/error.hpp"
#include "voxplore/links/mavlink/checksum.hpp"
#include "voxplore/links/mavlink/frame.hpp"
#include "voxplore/links/mavlink/messages.hpp"
#include "voxplore/links/mavlink/sha256.hpp"

using namespace voxplore::mavlink;

namespace {

std::string hex(const std::uint8_t* p, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s;
}

std::string sha(const std::string& text) {
  const auto d = Sha256::of(text.data(), text.size());
  return hex(d.data(), d.size());
}

SigningKey keyOf(std::uint8_t seed) {
  SigningKey k;
  for (std::size_t i = 0; i < k.secret.size(); ++i) k.secret[i] = std::uint8_t(seed + 7 * i);
  return k;
}

/// A payload of random bytes for `def`, its last byte non-zero.
std::vector<std::uint8_t> randomPayload(const MessageDef& def, std::mt19937& rng) {
  std::vector<std::uint8_t> p(kMaxPayload, 0);
  for (std::size_t i = 0; i < def.maxLength(); ++i) p[i] = std::uint8_t(rng());
  p[def.maxLength() - 1] |= 1;
  return p;
}

std::vector<std::uint8_t> concat(const std::vector<std::vector<std::uint8_t>>& parts) {
  std::vector<std::uint8_t> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

Heartbeat someHeartbeat(std::uint32_t custom_mode) {
  Heartbeat h;
  h.type = mav_type::kQuadrotor;
  h.autopilot = mav_autopilot::kPx4;
  h.base_mode = mav_mode_flag::kCustomModeEnabled | mav_mode_flag::kSafetyArmed;
  h.custom_mode = custom_mode;
  h.system_status = mav_state::kActive;
  return h;
}

}  // namespace

TEST(MavlinkChecksum, KnownAnswer) {
  EXPECT_EQ(checksum("123456789", 9), 0x6F91);
  EXPECT_EQ(checksum("", 0), 0xFFFF);
}

TEST(MavlinkSha256, Fips180KnownAnswers) {
  EXPECT_EQ(sha(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // One million 'a', fed in pieces that straddle the 64-byte blocks.
  Sha256 s;
  const std::string chunk(1000, 'a');
  for (int i = 0; i < 1000; ++i) s.update(chunk.data(), chunk.size());
  const auto d = s.finish();
  EXPECT_EQ(hex(d.data(), d.size()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Lengths around the padding boundary (55, 56, 64 bytes) agree between one update and many.
  for (std::size_t n : {55u, 56u, 63u, 64u, 65u, 119u, 120u}) {
    const std::string text(n, 'x');
    Sha256 piecewise;
    for (char c : text) piecewise.update(&c, 1);
    EXPECT_EQ(piecewise.finish(), Sha256::of(text.data(), text.size())) << n;
  }
}

// CRC_EXTRA and the payload lengths derived from the field lists, against the values the
// MAVLink project publishes with its generated headers (common.xml, minimal.xml).
TEST(MavlinkMessages, CrcExtraAndLengthsMatchThePublishedValues) {
  struct Published {
    std::uint32_t id;
    const char* name;
    int crc_extra, min_length, max_length;
  };
  const std::vector<Published> published = {
      {0, "HEARTBEAT", 50, 9, 9},
      {1, "SYS_STATUS", 124, 31, 43},
      {11, "SET_MODE", 89, 6, 6},
      {30, "ATTITUDE", 39, 28, 28},
      {31, "ATTITUDE_QUATERNION", 246, 32, 48},
      {32, "LOCAL_POSITION_NED", 185, 28, 28},
      {76, "COMMAND_LONG", 152, 33, 33},
      {77, "COMMAND_ACK", 143, 3, 10},
      {82, "SET_ATTITUDE_TARGET", 49, 39, 51},
      {83, "ATTITUDE_TARGET", 22, 37, 37},
      {84, "SET_POSITION_TARGET_LOCAL_NED", 143, 53, 53},
      {85, "POSITION_TARGET_LOCAL_NED", 140, 51, 51},
      {111, "TIMESYNC", 34, 16, 18},
      {147, "BATTERY_STATUS", 154, 36, 54},
      {245, "EXTENDED_SYS_STATE", 130, 2, 2},
      {253, "STATUSTEXT", 83, 51, 54},
      {331, "ODOMETRY", 91, 230, 233},
  };
  ASSERT_EQ(standardMessages().size(), published.size());
  for (const Published& p : published) {
    const MessageDef* def = MessageSet::standard().find(p.id);
    ASSERT_NE(def, nullptr) << p.name;
    EXPECT_EQ(def->name(), p.name);
    EXPECT_EQ(int(def->crcExtra()), p.crc_extra) << p.name;
    EXPECT_EQ(int(def->minLength()), p.min_length) << p.name;
    EXPECT_EQ(int(def->maxLength()), p.max_length) << p.name;
  }
}

TEST(MavlinkMessages, WireOrderSortsBaseFieldsBySizeAndKeepsExtensionsLast) {
  const MessageDef& d = SetPositionTargetLocalNed::def();
  EXPECT_EQ(d.fields().front().name, "time_boot_ms");
  EXPECT_EQ(d.field("x")->wire_offset, 4u);
  EXPECT_EQ(d.field("type_mask")->wire_offset, 48u);
  EXPECT_EQ(d.field("target_system")->wire_offset, 50u);
  EXPECT_EQ(d.field("coordinate_frame")->wire_offset, 52u);
  const MessageDef& ack = CommandAck::def();
  EXPECT_EQ(ack.field("command")->wire_offset, 0u);
  EXPECT_EQ(ack.field("result")->wire_offset, 2u);
  EXPECT_EQ(ack.field("progress")->wire_offset, 3u);      // extensions in declaration order,
  EXPECT_EQ(ack.field("result_param2")->wire_offset, 4u); // not sorted by size
  EXPECT_EQ(ack.field("target_component")->wire_offset, 9u);
}

TEST(MavlinkMessages, EveryMessageRoundTripsThroughItsStructAndAFrame) {
  std::mt19937 rng(7);
  FrameWriter writer(1, 191);
  FrameParser parser;
  for (const MessageDef* def : standardMessages()) {
    const std::vector<std::uint8_t> payload = randomPayload(*def, rng);
    // payload -> struct -> payload is the identity (every byte belongs to one field).
    std::vector<std::uint8_t> object(1024, 0), again(kMaxPayload, 0);
    def->unpack(payload.data(), object.data());
    def->pack(object.data(), again.data());
    EXPECT_EQ(again, payload) << def->name();
    const std::vector<std::uint8_t> frame = writer.write(*def, payload.data());
    EXPECT_EQ(frame.size(), kHeaderV2 + def->maxLength() + 2) << def->name();
    const std::vector<Frame> got = parser.push(frame.data(), frame.size());
    ASSERT_EQ(got.size(), 1u) << def->name();
    EXPECT_EQ(got[0].msgid, def->id());
    EXPECT_EQ(got[0].sysid, 1);
    EXPECT_EQ(got[0].compid, 191);
    EXPECT_TRUE(std::equal(payload.begin(), payload.end(), got[0].payload.begin())) << def->name();
  }
  EXPECT_EQ(parser.stats().frames, standardMessages().size());
  EXPECT_EQ(parser.peers().at(std::uint16_t(1 << 8 | 191)).lost, 0u);
}

TEST(MavlinkMessages, TypedFieldsSurviveARoundTrip) {
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 123456;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.coordinate_frame = mav_frame::kLocalNed;
  sp.type_mask = position_target_ignore::kAx | position_target_ignore::kAy | position_target_ignore::kAz;
  sp.x = 1.5f;
  sp.y = -2.25f;
  sp.z = -1.0f;
  sp.vx = 0.5f;
  sp.yaw = 3.0f;
  sp.yaw_rate = -0.125f;
  FrameWriter w(255, 190);
  const auto bytes = w.write(sp);
  FrameParser p;
  const auto frames = p.push(bytes.data(), bytes.size());
  ASSERT_EQ(frames.size(), 1u);
  const auto back = decode<SetPositionTargetLocalNed>(frames[0]);
  EXPECT_EQ(back.time_boot_ms, 123456u);
  EXPECT_EQ(back.type_mask, sp.type_mask);
  EXPECT_EQ(back.x, 1.5f);
  EXPECT_EQ(back.y, -2.25f);
  EXPECT_EQ(back.z, -1.0f);
  EXPECT_EQ(back.vx, 0.5f);
  EXPECT_EQ(back.vy, 0.0f);
  EXPECT_EQ(back.yaw_rate, -0.125f);

  Statustext st;
  st.severity = mav_severity::kWarning;
  const std::string text = "Preflight Fail: ekf2 missing data";
  std::memcpy(st.text.data(), text.data(), text.size());
  const auto sb = w.write(st);
  const auto sf = p.push(sb.data(), sb.size());
  ASSERT_EQ(sf.size(), 1u);
  const auto st2 = decode<Statustext>(sf[0]);
  EXPECT_EQ(std::string(st2.text.data()), text);

  Odometry od;
  od.time_usec = 0x0123456789ABCDEFull;
  od.q = {0.5f, 0.5f, -0.5f, 0.5f};
  od.pose_covariance[20] = 0.25f;
  od.estimator_type = mav_estimator_type::kVio;
  od.quality = -1;
  const auto ob = w.write(od);
  const auto of = p.push(ob.data(), ob.size());
  ASSERT_EQ(of.size(), 1u);
  const auto od2 = decode<Odometry>(of[0]);
  EXPECT_EQ(od2.time_usec, od.time_usec);
  EXPECT_EQ(od2.q, od.q);
  EXPECT_EQ(od2.pose_covariance[20], 0.25f);
  EXPECT_EQ(od2.estimator_type, mav_estimator_type::kVio);
  EXPECT_EQ(od2.quality, -1);
}

TEST(MavlinkFraming, TrailingZerosAreTruncatedOnSendAndZeroFilledOnReceive) {
  CommandAck ack;
  ack.command = mav_cmd::kComponentArmDisarm;
  ack.result = mav_result::kAccepted;  // 0: everything after the command id is zero
  FrameWriter w(1, 1);
  const auto bytes = w.write(ack);
  EXPECT_EQ(bytes[1], 2);  // 400 = 0x0190: both command bytes non-zero, the rest cut
  EXPECT_EQ(bytes.size(), kHeaderV2 + 2 + 2);
  Heartbeat zero;
  zero.mavlink_version = 0;
  const auto zb = w.write(zero);
  EXPECT_EQ(zb[1], 1);  // at least one byte stays
  FrameParser p;
  const auto frames = p.push(concat({bytes, zb}).data(), bytes.size() + zb.size());
  ASSERT_EQ(frames.size(), 2u);
  const auto back = decode<CommandAck>(frames[0]);
  EXPECT_EQ(back.command, 400);
  EXPECT_EQ(back.result, 0);
  EXPECT_EQ(back.result_param2, 0);
  EXPECT_EQ(frames[0].length, 2);
  for (std::size_t i = 2; i < kMaxPayload; ++i) EXPECT_EQ(frames[0].payload[i], 0);
}

TEST(MavlinkFraming, ACorruptedChecksumLosesOnlyThatFrame) {
  FrameWriter w(1, 1);
  auto a = w.write(someHeartbeat(1));
  const auto b = w.write(someHeartbeat(2));
  a[a.size() - 1] ^= 0x40;
  FrameParser p;
  const auto all = concat({a, b});
  const auto frames = p.push(all.data(), all.size());
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<Heartbeat>(frames[0]).custom_mode, 2u);
  EXPECT_EQ(p.stats().bad_checksums, 1u);
  // A flipped payload bit is caught too.
  auto c = w.write(someHeartbeat(3));
  c[kHeaderV2] ^= 1;
  EXPECT_TRUE(p.push(c.data(), c.size()).empty());
  EXPECT_EQ(p.stats().bad_checksums, 2u);
}

TEST(MavlinkFraming, AnUnknownIncompatibilityFlagDropsTheFrame) {
  FrameWriter w(1, 1);
  auto a = w.write(someHeartbeat(1));
  const auto b = w.write(someHeartbeat(2));
  a[2] = 0x02;  // a flag this code does not know: the frame cannot be understood
  FrameParser p;
  const auto all = concat({a, b});
  const auto frames = p.push(all.data(), all.size());
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<Heartbeat>(frames[0]).custom_mode, 2u);
  EXPECT_EQ(p.stats().bad_incompat_flags, 1u);
}

TEST(MavlinkFraming, FramesSplitAcrossReadsAreReassembled) {
  FrameWriter w(1, 1);
  std::vector<std::uint8_t> stream;
  for (std::uint32_t i = 0; i < 20; ++i) {
    const auto f = w.write(someHeartbeat(i));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  FrameParser one_by_one;
  std::vector<std::uint32_t> modes;
  for (std::uint8_t byte : stream)
    one_by_one.push(&byte, 1, [&](const Frame& f) { modes.push_back(decode<Heartbeat>(f).custom_mode); });
  ASSERT_EQ(modes.size(), 20u);
  for (std::uint32_t i = 0; i < 20; ++i) EXPECT_EQ(modes[i], i);
  EXPECT_EQ(one_by_one.stats().garbage_bytes, 0u);
  // Reads of 7 bytes: every frame boundary falls somewhere inside a read.
  FrameParser sevens;
  std::size_t n = 0;
  for (std::size_t at = 0; at < stream.size(); at += 7)
    n += sevens.push(stream.data() + at, std::min<std::size_t>(7, stream.size() - at)).size();
  EXPECT_EQ(n, 20u);
}

TEST(MavlinkFraming, GarbageBetweenFramesLosesNoGoodFrame) {
  std::mt19937 rng(11);
  FrameWriter w(1, 1);
  std::vector<std::uint8_t> stream;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    // Garbage rich in magic bytes, with lengths that would swallow the next frame.
    const int garbage = int(rng() % 40);
    for (int g = 0; g < garbage; ++g) {
      const std::uint32_t r = rng() % 8;
      stream.push_back(r == 0 ? kMagicV2 : r == 1 ? kMagicV1 : std::uint8_t(rng()));
    }
    const auto f = w.write(someHeartbeat(std::uint32_t(i)));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  // A trailing magic byte that would wait for a long frame.
  stream.push_back(kMagicV2);
  stream.push_back(200);
  FrameParser p;
  std::vector<std::uint32_t> modes;
  for (std::size_t at = 0; at < stream.size(); at += 13)
    p.push(stream.data() + at, std::min<std::size_t>(13, stream.size() - at),
           [&](const Frame& f) { modes.push_back(decode<Heartbeat>(f).custom_mode); });
  ASSERT_EQ(int(modes.size()), n);
  for (int i = 0; i < n; ++i) EXPECT_EQ(modes[std::size_t(i)], std::uint32_t(i));
  EXPECT_GT(p.stats().garbage_bytes, 1000u);
  EXPECT_EQ(p.peers().at(std::uint16_t(1 << 8 | 1)).lost, 0u);
}

TEST(MavlinkFraming, AFrameIsDeliveredAtOnceEvenBehindAnIncompleteCandidate) {
  // A stray magic byte with a long length must not hold back the good frame behind it until
  // 255 more bytes arrive.
  FrameWriter w(1, 1);
  std::vector<std::uint8_t> stream = {kMagicV2, 250, 0, 0, 1, 1, 1, 0, 0, 0};
  const auto f = w.write(someHeartbeat(5));
  stream.insert(stream.end(), f.begin(), f.end());
  FrameParser p;
  const auto frames = p.push(stream.data(), stream.size());
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<Heartbeat>(frames[0]).custom_mode, 5u);
}

TEST(MavlinkFraming, V1FramesAreAccepted) {
  Heartbeat h = someHeartbeat(77);
  std::vector<std::uint8_t> payload(kMaxPayload, 0);
  Heartbeat::def().pack(&h, payload.data());
  const auto v1 = writeFrameV1(Heartbeat::def(), payload.data(), 9, 3, 4);
  EXPECT_EQ(v1[0], kMagicV1);
  EXPECT_EQ(v1.size(), kHeaderV1 + 9 + 2);
  FrameParser p;
  const auto frames = p.push(v1.data(), v1.size());
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].version, 1);
  EXPECT_EQ(frames[0].seq, 9);
  EXPECT_EQ(frames[0].sysid, 3);
  EXPECT_EQ(frames[0].compid, 4);
  EXPECT_EQ(decode<Heartbeat>(frames[0]).custom_mode, 77u);
  EXPECT_EQ(p.stats().v1_frames, 1u);
  EXPECT_THROW(writeFrameV1(Odometry::def(), payload.data(), 0, 1, 1), voxplore::InvalidArgument);
}

TEST(MavlinkFraming, UnknownMessagesAreCountedAndSkipped) {
  // A well-formed frame of a message this set does not know (id 9999, any checksum).
  std::vector<std::uint8_t> unknown = {kMagicV2, 4, 0, 0, 0, 1, 1, 0x0F, 0x27, 0x00, kMagicV2, kMagicV1, 3, 4, 0x12, 0x34};
  FrameWriter w(1, 1);
  const auto good = w.write(someHeartbeat(8));
  const auto all = concat({good, unknown, good});
  FrameParser p;
  const auto frames = p.push(all.data(), all.size());
  EXPECT_EQ(frames.size(), 2u);
  EXPECT_EQ(p.stats().unknown_ids, 1u);
  EXPECT_EQ(p.stats().garbage_bytes, 0u);  // skipped whole: its magic-looking bytes are not rescanned
  // A parser that knows only HEARTBEAT skips the rest.
  MessageSet only({&Heartbeat::def()});
  FrameParser q(only);
  const auto ack = w.write(CommandAck{});
  const auto two = concat({ack, good});
  EXPECT_EQ(q.push(two.data(), two.size()).size(), 1u);
  EXPECT_EQ(q.stats().unknown_ids, 1u);
}

TEST(MavlinkFraming, FramesAddressedToOthersAreIgnored) {
  FrameWriter gcs(255, 190);
  CommandLong mine, other_system, other_component, broadcast;
  mine.target_system = 1;
  mine.target_component = 191;
  other_system.target_system = 2;
  other_system.target_component = 191;
  other_component.target_system = 1;
  other_component.target_component = 1;
  broadcast.target_system = 0;
  const auto all = concat({gcs.write(mine), gcs.write(other_system), gcs.write(other_component), gcs.write(broadcast),
                           gcs.write(someHeartbeat(0))});
  FrameParser p;
  p.setOwnAddress(1, 191);
  const auto frames = p.push(all.data(), all.size());
  ASSERT_EQ(frames.size(), 3u);  // mine, the broadcast, the heartbeat (no target)
  EXPECT_EQ(frames[0].msgid, CommandLong::kId);
  EXPECT_EQ(decode<CommandLong>(frames[0]).target_system, 1);
  EXPECT_EQ(decode<CommandLong>(frames[1]).target_system, 0);
  EXPECT_EQ(frames[2].msgid, Heartbeat::kId);
  EXPECT_EQ(p.stats().not_for_us, 2u);
  EXPECT_EQ(p.peers().at(std::uint16_t(255 << 8 | 190)).lost, 0u);  // still counted in the sequence
}

TEST(MavlinkFraming, SequenceGapsAreCountedPerPeer) {
  FrameWriter a(1, 1), b(2, 1);
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 300; ++i) {  // across the 255 -> 0 wrap
    const auto fa = a.write(someHeartbeat(0));
    const auto fb = b.write(someHeartbeat(0));
    if (i % 10 != 3) stream.insert(stream.end(), fa.begin(), fa.end());  // a loses 30
    if (i != 100 && i != 101) stream.insert(stream.end(), fb.begin(), fb.end());  // b loses 2
  }
  FrameParser p;
  p.push(stream.data(), stream.size());
  EXPECT_EQ(p.peers().at(std::uint16_t(1 << 8 | 1)).received, 270u);
  EXPECT_EQ(p.peers().at(std::uint16_t(1 << 8 | 1)).lost, 30u);
  EXPECT_EQ(p.peers().at(std::uint16_t(2 << 8 | 1)).received, 298u);
  EXPECT_EQ(p.peers().at(std::uint16_t(2 << 8 | 1)).lost, 2u);
}

TEST(MavlinkSigning, SignedFramesAreVerifiedAndReplaysRefused) {
  std::uint64_t wall_us = 1'800'000'000'000'000ull;  // 2027-01-15, in µs since 1970
  auto clock = [&wall_us] { return wall_us; };
  FrameWriter w(1, 1);
  w.enableSigning(keyOf(3), 5, clock);
  const auto f1 = w.write(someHeartbeat(1));
  wall_us += 20;
  const auto f2 = w.write(someHeartbeat(2));
  ASSERT_EQ(f1.size(), kHeaderV2 + 9 + 2 + kSignatureLength);
  EXPECT_EQ(f1[2], kIncompatSigned);
  EXPECT_EQ(f1[kHeaderV2 + 9 + 2], 5);  // link id
  std::uint64_t ts = 0;
  for (int i = 0; i < 6; ++i) ts |= std::uint64_t(f1[kHeaderV2 + 9 + 3 + std::size_t(i)]) << (8 * i);
  EXPECT_EQ(ts, (wall_us - 20 - 1420070400ull * 1000000ull) / 10);

  FrameParser p;
  p.enableSigning(keyOf(3), true, clock);
  auto frames = p.push(f1.data(), f1.size());
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].is_signed);
  EXPECT_EQ(frames[0].link_id, 5);
  EXPECT_EQ(frames[0].timestamp, ts);
  // The same frame again is a replay.
  EXPECT_TRUE(p.push(f1.data(), f1.size()).empty());
  EXPECT_EQ(p.stats().replayed, 1u);
  EXPECT_EQ(p.push(f2.data(), f2.size()).size(), 1u);
  EXPECT_EQ(p.stats().signed_frames, 2u);

  // A wrong key.
  FrameParser wrong;
  wrong.enableSigning(keyOf(4), true, clock);
  EXPECT_TRUE(wrong.push(f1.data(), f1.size()).empty());
  EXPECT_EQ(wrong.stats().bad_signatures, 1u);
  // A tampered signature byte.
  auto tampered = f2;
  tampered[kHeaderV2 + 9 + 2 + kSignatureLength - 1] ^= 1;  // the last signature byte
  FrameParser q;
  q.enableSigning(keyOf(3), true, clock);
  EXPECT_TRUE(q.push(tampered.data(), tampered.size()).empty());
  EXPECT_EQ(q.stats().bad_signatures, 1u);

  // Unsigned frames are refused when signing is required, taken when it is not.
  FrameWriter plain(1, 1);
  const auto u = plain.write(someHeartbeat(9));
  EXPECT_TRUE(p.push(u.data(), u.size()).empty());
  EXPECT_EQ(p.stats().unsigned_rejected, 1u);
  FrameParser lenient;
  lenient.enableSigning(keyOf(3), false, clock);
  EXPECT_EQ(lenient.push(u.data(), u.size()).size(), 1u);
}

TEST(MavlinkSigning, ANewStreamWithAnOldTimestampIsRefused) {
  std::uint64_t wall_us = 1'800'000'000'000'000ull;
  FrameWriter old_writer(1, 1);
  old_writer.enableSigning(keyOf(3), 0, [&] { return wall_us - 61'000'000ull; });  // 61 s behind
  FrameWriter recent_writer(2, 1);
  recent_writer.enableSigning(keyOf(3), 0, [&] { return wall_us - 59'000'000ull; });  // 59 s behind
  const auto old_frame = old_writer.write(someHeartbeat(1));
  const auto recent_frame = recent_writer.write(someHeartbeat(2));
  FrameParser p;
  p.enableSigning(keyOf(3), true, [&] { return wall_us; });
  EXPECT_TRUE(p.push(old_frame.data(), old_frame.size()).empty());
  EXPECT_EQ(p.stats().replayed, 1u);
  EXPECT_EQ(p.push(recent_frame.data(), recent_frame.size()).size(), 1u);
  // Streams are told apart by link id: link 1 of system 2 is a new stream.
  FrameWriter other_link(2, 1);
  other_link.enableSigning(keyOf(3), 1, [&] { return wall_us; });
  const auto f = other_link.write(someHeartbeat(3));
  EXPECT_EQ(p.push(f.data(), f.size()).size(), 1u);
}

TEST(MavlinkParser, HostileBytesKeepTheBufferBounded) {
  std::mt19937 rng(5);
  FrameParser p;
  std::vector<std::uint8_t> chunk(65536);
  std::size_t most = 0;
  for (int round = 0; round < 16; ++round) {
    for (auto& c : chunk) {
      const std::uint32_t r = rng() % 4;
      c = r == 0 ? kMagicV2 : r == 1 ? 0xFF : std::uint8_t(rng());
    }
    p.push(chunk.data(), chunk.size());
    most = std::max(most, p.buffered());
  }
  EXPECT_LE(most, kMaxFrameLength + 1);
  EXPECT_EQ(p.stats().bytes, 16u * 65536u);
}
