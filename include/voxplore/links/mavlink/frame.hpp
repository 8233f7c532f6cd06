// MAVLink framing: v2 frames written (payload trailing zeros truncated, optional signing),
// v1 and v2 frames read from a byte stream (resynchronising after garbage or a bad checksum
// without losing the next good frame; unknown message ids counted and skipped; frames for
// other systems ignored; signatures checked with replay protection; sequence loss counted per
// peer). Nothing here throws on received bytes, and nothing it keeps grows without bound.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "voxplore/links/mavlink/message_def.hpp"

namespace voxplore::mavlink {

constexpr std::uint8_t kMagicV1 = 0xFE;
constexpr std::uint8_t kMagicV2 = 0xFD;
constexpr std::uint8_t kIncompatSigned = 0x01;
constexpr std::size_t kHeaderV1 = 6;   ///< magic .. msgid
constexpr std::size_t kHeaderV2 = 10;  ///< magic .. msgid
constexpr std::size_t kSignatureLength = 13;
constexpr std::size_t kMaxFrameLength = kHeaderV2 + kMaxPayload + 2 + kSignatureLength;

/// Signing timestamps: 10 µs units since 2015-01-01 00:00:00 UTC (48 bits).
constexpr std::uint64_t kSigningEpochUnixS = 1420070400;
std::uint64_t signingTimestampFromUnixUs(std::uint64_t unix_us);

/// A decoded frame: the header, the payload zero-filled to kMaxPayload, the signature.
struct Frame {
  std::uint8_t version = 2;  ///< 1 or 2
  std::uint8_t incompat_flags = 0, compat_flags = 0;
  std::uint8_t seq = 0, sysid = 0, compid = 0;
  std::uint32_t msgid = 0;
  std::uint8_t length = 0;  ///< payload bytes on the wire
  std::array<std::uint8_t, kMaxPayload> payload{};
  bool is_signed = false;
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  ///< signing timestamp (10 µs units since 2015)
  std::array<std::uint8_t, 6> signature{};
};

/// The messages a parser knows (their CRC_EXTRA and lengths) by id.
class MessageSet {
 public:
  MessageSet() = default;
  explicit MessageSet(const std::vector<const MessageDef*>& defs);
  void add(const MessageDef& def);
  const MessageDef* find(std::uint32_t id) const;
  /// Every message of messages.hpp.
  static const MessageSet& standard();

 private:
  std::map<std::uint32_t, const MessageDef*> by_id_;
};

struct SigningKey {
  std::array<std::uint8_t, 32> secret{};
  /// The key of 64 hexadecimal digits; nullopt for anything else.
  static std::optional<SigningKey> fromHex(const std::string& hex);
};

/// The 48-bit signature: the first 6 bytes of SHA-256(secret, frame header from the magic byte,
/// payload, checksum, link id, timestamp).
std::array<std::uint8_t, 6> signatureOf(const SigningKey& key, const std::uint8_t* frame, std::size_t length_before_signature,
                                        std::uint8_t link_id, std::uint64_t timestamp);

/// Writes v2 frames from one (system, component), numbering them.
class FrameWriter {
 public:
  FrameWriter(std::uint8_t sysid, std::uint8_t compid);
  /// Signs every frame from now on with `link_id`; `unix_us` reads the wall clock (its
  /// timestamps are made strictly increasing).
  void enableSigning(const SigningKey& key, std::uint8_t link_id, std::function<std::uint64_t()> unix_us = nullptr);
  void disableSigning() { signing_.reset(); }

  /// The frame of a payload packed by `def` (maxLength() bytes); trailing zero bytes are not
  /// sent (at least one payload byte is).
  std::vector<std::uint8_t> write(const MessageDef& def, const std::uint8_t* payload);
  template <class M> std::vector<std::uint8_t> write(const M& message) {
    std::array<std::uint8_t, kMaxPayload> payload{};
    M::def().pack(&message, payload.data());
    return write(M::def(), payload.data());
  }
  std::uint8_t sysid() const { return sysid_; }
  std::uint8_t compid() const { return compid_; }
  std::uint8_t nextSeq() const { return seq_; }

 private:
  struct Signing {
    SigningKey key;
    std::uint8_t link_id = 0;
    std::function<std::uint64_t()> unix_us;
    std::uint64_t last_timestamp = 0;
  };
  std::uint8_t sysid_, compid_, seq_ = 0;
  std::optional<Signing> signing_;
};

/// A MAVLink v1 frame (full payload, no signing): for peers that speak only v1, and tests.
std::vector<std::uint8_t> writeFrameV1(const MessageDef& def, const std::uint8_t* payload, std::uint8_t seq, std::uint8_t sysid,
                                       std::uint8_t compid);

struct ParserStats {
  std::uint64_t frames = 0;             ///< delivered
  std::uint64_t v1_frames = 0;          ///< of them v1
  std::uint64_t signed_frames = 0;      ///< of them signed and verified
  std::uint64_t bytes = 0;              ///< pushed
  std::uint64_t garbage_bytes = 0;      ///< skipped outside any frame
  std::uint64_t bad_checksums = 0;
  std::uint64_t bad_incompat_flags = 0; ///< frames with an incompatibility flag this code lacks
  std::uint64_t unknown_ids = 0;        ///< frames of messages not in the set, skipped
  std::uint64_t not_for_us = 0;         ///< addressed to another system or component
  std::uint64_t unsigned_rejected = 0;  ///< unsigned frames while signing is required
  std::uint64_t bad_signatures = 0;
  std::uint64_t replayed = 0;           ///< signed with an old or repeated timestamp
  std::uint64_t streams_refused = 0;    ///< signed streams over the table's bound
};

struct PeerStats {
  std::uint64_t received = 0;
  std::uint64_t lost = 0;  ///< gaps in the sequence numbers
  std::uint8_t last_seq = 0;
};

class FrameParser {
 public:
  explicit FrameParser(const MessageSet& messages = MessageSet::standard());
  /// Frames with a target_system other than 0 and `sysid` (or a target_component other than 0
  /// and `compid`) are counted and not delivered. Without it, every frame is delivered.
  void setOwnAddress(std::uint8_t sysid, std::uint8_t compid);
  /// Verifies signed frames with `key`; with `require_signed`, unsigned frames are refused.
  /// `unix_us` reads the wall clock (a new stream's first timestamp may be at most one minute
  /// older than the newest timestamp known).
  void enableSigning(const SigningKey& key, bool require_signed, std::function<std::uint64_t()> unix_us = nullptr);

  /// Takes received bytes; calls on_frame for each good frame, in order.
  void push(const std::uint8_t* data, std::size_t n, const std::function<void(const Frame&)>& on_frame);
  /// The same, returning the frames.
  std::vector<Frame> push(const std::uint8_t* data, std::size_t n);

  const ParserStats& stats() const { return stats_; }
  /// Per (sysid, compid) sender.
  const std::map<std::uint16_t, PeerStats>& peers() const { return peers_; }
  std::size_t buffered() const { return buffer_.size(); }

  /// Bounds of the signing streams table (as the reference implementation's 16, but more).
  static constexpr std::size_t kMaxSigningStreams = 64;

 private:
  enum class Verdict { kNeedMore, kGarbage, kSkip, kFrame };
  Verdict examine(std::size_t at, std::size_t* consumed, Frame* frame, bool probe_only);
  bool checkSignature(const std::uint8_t* frame_bytes, std::size_t length_before_signature, Frame* frame, bool probe_only);
  void process(const std::function<void(const Frame&)>& on_frame);

  const MessageSet* messages_;
  std::vector<std::uint8_t> buffer_;
  ParserStats stats_;
  std::map<std::uint16_t, PeerStats> peers_;
  std::optional<std::pair<std::uint8_t, std::uint8_t>> own_;
  struct Signing {
    SigningKey key;
    bool require = false;
    std::function<std::uint64_t()> unix_us;
    std::uint64_t newest = 0;                   ///< newest timestamp known
    std::map<std::uint32_t, std::uint64_t> streams;  ///< (sysid, compid, link) -> last timestamp
  };
  std::optional<Signing> signing_;
};

}  // namespace voxplore::mavlink
