#include "voxplore/links/mavlink/frame.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "voxplore/core/error.hpp"
#include "voxplore/links/mavlink/checksum.hpp"
#include "voxplore/links/mavlink/messages.hpp"
#include "voxplore/links/mavlink/sha256.hpp"

namespace voxplore::mavlink {
namespace {

std::uint64_t systemUnixUs() {
  return std::uint64_t(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

/// A new signing stream may start at most one minute (6e6 units of 10 µs) before the newest
/// timestamp known (the MAVLink signing specification's rule for unknown streams).
constexpr std::uint64_t kNewStreamWindow = 6000000;

std::uint16_t frameChecksum(const std::uint8_t* frame, std::size_t header, std::size_t length, std::uint8_t crc_extra) {
  // Everything after the magic byte up to the end of the payload, then CRC_EXTRA.
  return checksumAccumulate(crc_extra, checksum(frame + 1, header - 1 + length));
}

}  // namespace

std::uint64_t signingTimestampFromUnixUs(std::uint64_t unix_us) {
  const std::uint64_t epoch_us = kSigningEpochUnixS * 1000000ull;
  return unix_us <= epoch_us ? 0 : (unix_us - epoch_us) / 10;
}

MessageSet::MessageSet(const std::vector<const MessageDef*>& defs) {
  for (const MessageDef* d : defs) add(*d);
}

void MessageSet::add(const MessageDef& def) { by_id_[def.id()] = &def; }

const MessageDef* MessageSet::find(std::uint32_t id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : it->second;
}

const MessageSet& MessageSet::standard() {
  static const MessageSet set(standardMessages());
  return set;
}

std::optional<SigningKey> SigningKey::fromHex(const std::string& hex) {
  if (hex.size() != 64 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) return std::nullopt;
  SigningKey k;
  for (std::size_t i = 0; i < k.secret.size(); ++i) k.secret[i] = std::uint8_t(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
  return k;
}

std::array<std::uint8_t, 6> signatureOf(const SigningKey& key, const std::uint8_t* frame, std::size_t length_before_signature,
                                        std::uint8_t link_id, std::uint64_t timestamp) {
  Sha256 sha;
  sha.update(key.secret.data(), key.secret.size());
  sha.update(frame, length_before_signature);
  std::uint8_t tail[7];
  tail[0] = link_id;
  for (int i = 0; i < 6; ++i) tail[1 + i] = std::uint8_t(timestamp >> (8 * i));
  sha.update(tail, sizeof(tail));
  const Sha256::Digest d = sha.finish();
  std::array<std::uint8_t, 6> out{};
  std::copy(d.begin(), d.begin() + 6, out.begin());
  return out;
}

FrameWriter::FrameWriter(std::uint8_t sysid, std::uint8_t compid) : sysid_(sysid), compid_(compid) {}

void FrameWriter::enableSigning(const SigningKey& key, std::uint8_t link_id, std::function<std::uint64_t()> unix_us) {
  Signing s;
  s.key = key;
  s.link_id = link_id;
  s.unix_us = unix_us ? std::move(unix_us) : std::function<std::uint64_t()>(systemUnixUs);
  signing_ = std::move(s);
}

std::vector<std::uint8_t> FrameWriter::write(const MessageDef& def, const std::uint8_t* payload) {
  // MAVLink v2 drops the payload's trailing zero bytes; one byte always stays.
  std::size_t length = def.maxLength();
  while (length > 1 && payload[length - 1] == 0) --length;
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderV2 + length + 2 + (signing_ ? kSignatureLength : 0));
  out.push_back(kMagicV2);
  out.push_back(std::uint8_t(length));
  out.push_back(signing_ ? kIncompatSigned : 0);
  out.push_back(0);
  out.push_back(seq_++);
  out.push_back(sysid_);
  out.push_back(compid_);
  out.push_back(std::uint8_t(def.id() & 0xFF));
  out.push_back(std::uint8_t((def.id() >> 8) & 0xFF));
  out.push_back(std::uint8_t((def.id() >> 16) & 0xFF));
  out.insert(out.end(), payload, payload + length);
  const std::uint16_t crc = frameChecksum(out.data(), kHeaderV2, length, def.crcExtra());
  out.push_back(std::uint8_t(crc & 0xFF));
  out.push_back(std::uint8_t(crc >> 8));
  if (signing_) {
    const std::uint64_t now = signingTimestampFromUnixUs(signing_->unix_us());
    const std::uint64_t ts = std::max(now, signing_->last_timestamp + 1) & 0xFFFFFFFFFFFFull;
    signing_->last_timestamp = ts;
    const auto sig = signatureOf(signing_->key, out.data(), out.size(), signing_->link_id, ts);
    out.push_back(signing_->link_id);
    for (int i = 0; i < 6; ++i) out.push_back(std::uint8_t(ts >> (8 * i)));
    out.insert(out.end(), sig.begin(), sig.end());
  }
  return out;
}

std::vector<std::uint8_t> writeFrameV1(const MessageDef& def, const std::uint8_t* payload, std::uint8_t seq, std::uint8_t sysid,
                                       std::uint8_t compid) {
  if (def.id() > 0xFF) throw InvalidArgument("MAVLink v1 cannot carry " + def.name() + " (id " + std::to_string(def.id()) + " over 255)");
  const std::size_t length = def.minLength();  // v1 carries no extensions
  std::vector<std::uint8_t> out{kMagicV1, std::uint8_t(length), seq, sysid, compid, std::uint8_t(def.id())};
  out.insert(out.end(), payload, payload + length);
  const std::uint16_t crc = frameChecksum(out.data(), kHeaderV1, length, def.crcExtra());
  out.push_back(std::uint8_t(crc & 0xFF));
  out.push_back(std::uint8_t(crc >> 8));
  return out;
}

FrameParser::FrameParser(const MessageSet& messages) : messages_(&messages) {}

void FrameParser::setOwnAddress(std::uint8_t sysid, std::uint8_t compid) { own_ = std::make_pair(sysid, compid); }

void FrameParser::enableSigning(const SigningKey& key, bool require_signed, std::function<std::uint64_t()> unix_us) {
  Signing s;
  s.key = key;
  s.require = require_signed;
  s.unix_us = unix_us ? std::move(unix_us) : std::function<std::uint64_t()>(systemUnixUs);
  signing_ = std::move(s);
}

bool FrameParser::checkSignature(const std::uint8_t* bytes, std::size_t length_before_signature, Frame* frame, bool probe_only) {
  const std::uint8_t* sig = bytes + length_before_signature;
  frame->link_id = sig[0];
  frame->timestamp = 0;
  for (int i = 0; i < 6; ++i) frame->timestamp |= std::uint64_t(sig[1 + i]) << (8 * i);
  std::copy(sig + 7, sig + 13, frame->signature.begin());
  if (!signing_ || probe_only) return true;  // nothing to check it with: taken as it is
  const auto expected = signatureOf(signing_->key, bytes, length_before_signature, frame->link_id, frame->timestamp);
  if (!std::equal(expected.begin(), expected.end(), frame->signature.begin())) {
    ++stats_.bad_signatures;
    return false;
  }
  signing_->newest = std::max(signing_->newest, signingTimestampFromUnixUs(signing_->unix_us()));
  const std::uint32_t key = (std::uint32_t(frame->sysid) << 16) | (std::uint32_t(frame->compid) << 8) | frame->link_id;
  const auto it = signing_->streams.find(key);
  if (it != signing_->streams.end()) {
    if (frame->timestamp <= it->second) {
      ++stats_.replayed;
      return false;
    }
    it->second = frame->timestamp;
  } else {
    if (frame->timestamp + kNewStreamWindow < signing_->newest) {
      ++stats_.replayed;
      return false;
    }
    if (signing_->streams.size() >= kMaxSigningStreams) {
      ++stats_.streams_refused;
      return false;
    }
    signing_->streams.emplace(key, frame->timestamp);
  }
  signing_->newest = std::max(signing_->newest, frame->timestamp);
  return true;
}

// What starts at buffer_[at] (a magic byte). kFrame / kSkip consume *consumed bytes; kGarbage
// one byte; kNeedMore waits. With probe_only, nothing is counted: it answers "does a good frame
// of a known message start here?".
FrameParser::Verdict FrameParser::examine(std::size_t at, std::size_t* consumed, Frame* frame, bool probe_only) {
  const std::uint8_t* b = buffer_.data() + at;
  const std::size_t available = buffer_.size() - at;
  const bool v2 = b[0] == kMagicV2;
  const std::size_t header = v2 ? kHeaderV2 : kHeaderV1;
  if (available < header) return Verdict::kNeedMore;
  const std::size_t length = b[1];
  std::uint8_t incompat = 0;
  if (v2) {
    incompat = b[2];
    if ((incompat & ~kIncompatSigned) != 0) {
      if (!probe_only) ++stats_.bad_incompat_flags;
      return Verdict::kGarbage;
    }
  }
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = header + length + 2 + (is_signed ? kSignatureLength : 0);
  if (available < total) return Verdict::kNeedMore;
  const std::uint32_t msgid = v2 ? (std::uint32_t(b[7]) | (std::uint32_t(b[8]) << 8) | (std::uint32_t(b[9]) << 16)) : b[5];
  const MessageDef* def = messages_->find(msgid);
  if (def == nullptr) {
    if (probe_only) return Verdict::kGarbage;
    // An unknown message cannot be checked: it is skipped whole only when the next frame
    // starts right after it and no good frame starts inside it; otherwise this magic byte
    // was garbage.
    if (available < total + 1) return Verdict::kNeedMore;
    const std::uint8_t next = b[total];
    bool inside = false;
    for (std::size_t k = 1; k < total && !inside; ++k) {
      if (b[k] != kMagicV1 && b[k] != kMagicV2) continue;
      std::size_t c = 0;
      inside = examine(at + k, &c, nullptr, true) == Verdict::kFrame;
    }
    if ((next == kMagicV1 || next == kMagicV2) && !inside) {
      ++stats_.unknown_ids;
      *consumed = total;
      return Verdict::kSkip;
    }
    return Verdict::kGarbage;
  }
  const std::uint16_t crc = frameChecksum(b, header, length, def->crcExtra());
  if (b[header + length] != std::uint8_t(crc & 0xFF) || b[header + length + 1] != std::uint8_t(crc >> 8)) {
    if (!probe_only) ++stats_.bad_checksums;
    return Verdict::kGarbage;
  }
  *consumed = total;
  if (probe_only) return Verdict::kFrame;

  frame->version = v2 ? 2 : 1;
  frame->incompat_flags = incompat;
  frame->compat_flags = v2 ? b[3] : 0;
  frame->seq = v2 ? b[4] : b[2];
  frame->sysid = v2 ? b[5] : b[3];
  frame->compid = v2 ? b[6] : b[4];
  frame->msgid = msgid;
  frame->length = std::uint8_t(length);
  frame->payload.fill(0);  // v2 truncation: the missing bytes are zeros
  std::copy(b + header, b + header + length, frame->payload.begin());
  frame->is_signed = is_signed;
  frame->link_id = 0;
  frame->timestamp = 0;
  frame->signature.fill(0);
  if (is_signed) {
    if (!checkSignature(b, header + length + 2, frame, false)) return Verdict::kSkip;
  } else if (signing_ && signing_->require) {
    ++stats_.unsigned_rejected;
    return Verdict::kSkip;
  }
  PeerStats& peer = peers_[std::uint16_t((frame->sysid << 8) | frame->compid)];
  if (peer.received > 0) peer.lost += std::uint8_t(frame->seq - std::uint8_t(peer.last_seq + 1));
  peer.received++;
  peer.last_seq = frame->seq;
  if (own_) {
    const auto target = def->target(frame->payload.data());
    if (target && ((target->first != 0 && target->first != own_->first) || (target->second != 0 && target->second != own_->second))) {
      ++stats_.not_for_us;
      return Verdict::kSkip;
    }
  }
  return Verdict::kFrame;
}

void FrameParser::process(const std::function<void(const Frame&)>& on_frame) {
  std::size_t at = 0;
  Frame frame;
  while (at < buffer_.size()) {
    const std::uint8_t c = buffer_[at];
    if (c != kMagicV1 && c != kMagicV2) {
      ++stats_.garbage_bytes;
      ++at;
      continue;
    }
    std::size_t consumed = 0;
    Verdict v = examine(at, &consumed, &frame, false);
    if (v == Verdict::kNeedMore) {
      // A candidate still incomplete; if a good frame already sits complete inside the bytes
      // it would cover, the candidate was garbage: do not hold that frame back.
      bool inside = false;
      for (std::size_t k = at + 1; k < buffer_.size() && !inside; ++k) {
        if (buffer_[k] != kMagicV1 && buffer_[k] != kMagicV2) continue;
        std::size_t c2 = 0;
        inside = examine(k, &c2, nullptr, true) == Verdict::kFrame;
      }
      if (!inside) break;
      v = Verdict::kGarbage;
    }
    if (v == Verdict::kGarbage) {
      ++stats_.garbage_bytes;
      ++at;
      continue;
    }
    at += consumed;
    if (v == Verdict::kFrame) {
      ++stats_.frames;
      if (frame.version == 1) ++stats_.v1_frames;
      if (frame.is_signed && signing_) ++stats_.signed_frames;
      on_frame(frame);
    }
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(at));
}

void FrameParser::push(const std::uint8_t* data, std::size_t n, const std::function<void(const Frame&)>& on_frame) {
  stats_.bytes += n;
  // In slices, so that the buffer never holds more than one slice and one frame.
  constexpr std::size_t kSlice = 4096;
  while (n > 0) {
    const std::size_t take = std::min(n, kSlice);
    buffer_.insert(buffer_.end(), data, data + take);
    data += take;
    n -= take;
    process(on_frame);
  }
}

std::vector<Frame> FrameParser::push(const std::uint8_t* data, std::size_t n) {
  std::vector<Frame> out;
  push(data, n, [&out](const Frame& f) { out.push_back(f); });
  return out;
}

}  // namespace voxplore::mavlink
