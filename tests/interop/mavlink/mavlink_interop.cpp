// voxplore's side of the MAVLink interoperability test (tests/interop/mavlink/interop.mjs,
// against node-mavlink, an independent implementation):
//
//   mavlink_interop write FILE              every message of the codec with deterministic values
//                                           (and two signed frames) into FILE; one JSON line per
//                                           frame on stdout: what was written
//   mavlink_interop read FILE [--key HEX]   the frames of FILE decoded, one JSON line each
//   mavlink_interop defs -                  each message's id, CRC_EXTRA, lengths and fields in
//                                           wire order, one JSON line each
//
// JSON lines: {"name", "seq", "sysid", "compid", "signed", "signature_ok", "link_id",
// "timestamp", "fields": {xml_name: value}}; 64-bit integers as strings, floats printed with 17
// significant digits of the widened float (exact), char arrays as strings.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "voxplore/core/error.hpp"
#include "voxplore/links/mavlink/frame.hpp"
#include "voxplore/links/mavlink/messages.hpp"

using namespace voxplore::mavlink;

namespace {

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof(b), "\\u%04x", static_cast<unsigned char>(c));
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::uint64_t readLe(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < n; ++k) v |= std::uint64_t(p[k]) << (8 * k);
  return v;
}

std::string elementJson(FieldType type, const std::uint8_t* p) {
  const std::uint64_t u = readLe(p, fieldTypeSize(type));
  char b[64];
  switch (type) {
    case FieldType::kUint8: return std::to_string(std::uint8_t(u));
    case FieldType::kInt8: return std::to_string(std::int8_t(std::uint8_t(u)));
    case FieldType::kUint16: return std::to_string(std::uint16_t(u));
    case FieldType::kInt16: return std::to_string(std::int16_t(std::uint16_t(u)));
    case FieldType::kUint32: return std::to_string(std::uint32_t(u));
    case FieldType::kInt32: return std::to_string(std::int32_t(std::uint32_t(u)));
    case FieldType::kUint64: return "\"" + std::to_string(u) + "\"";
    case FieldType::kInt64: return "\"" + std::to_string(std::int64_t(u)) + "\"";
    case FieldType::kFloat: {
      float f;
      const std::uint32_t bits = std::uint32_t(u);
      std::memcpy(&f, &bits, 4);
      if (!std::isfinite(f)) return std::isnan(f) ? "\"NaN\"" : (f > 0 ? "\"Infinity\"" : "\"-Infinity\"");
      std::snprintf(b, sizeof(b), "%.17g", double(f));
      return b;
    }
    case FieldType::kDouble: {
      double d;
      std::memcpy(&d, &u, 8);
      std::snprintf(b, sizeof(b), "%.17g", d);
      return b;
    }
    case FieldType::kChar: break;
  }
  return "null";
}

std::string fieldsJson(const MessageDef& def, const std::uint8_t* payload) {
  std::string out = "{";
  bool first = true;
  for (const FieldDef& f : def.fields()) {
    if (!first) out += ",";
    first = false;
    out += jsonString(f.name) + ":";
    const std::uint8_t* p = payload + f.wire_offset;
    if (f.type == FieldType::kChar) {
      std::string s;
      for (std::size_t i = 0; i < f.elementCount() && p[i] != 0; ++i) s += char(p[i]);
      out += jsonString(s);
    } else if (f.array_length > 0) {
      out += "[";
      for (std::size_t e = 0; e < f.array_length; ++e)
        out += (e ? "," : "") + elementJson(f.type, p + e * fieldTypeSize(f.type));
      out += "]";
    } else {
      out += elementJson(f.type, p);
    }
  }
  return out + "}";
}

std::string frameJson(const Frame& frame, const MessageDef& def, bool signature_ok) {
  std::ostringstream s;
  s << "{\"name\":" << jsonString(def.name()) << ",\"seq\":" << int(frame.seq) << ",\"sysid\":" << int(frame.sysid)
    << ",\"compid\":" << int(frame.compid) << ",\"signed\":" << (frame.is_signed ? "true" : "false");
  if (frame.is_signed)
    s << ",\"signature_ok\":" << (signature_ok ? "true" : "false") << ",\"link_id\":" << int(frame.link_id)
      << ",\"timestamp\":" << frame.timestamp;
  s << ",\"fields\":" << fieldsJson(def, frame.payload.data()) << "}";
  return s.str();
}

/// Deterministic values for every field: different per field and element, covering signs,
/// the upper halves of unsigned types and fractions that are not binary.
void fillPayload(const MessageDef& def, std::uint8_t* payload) {
  std::size_t k = 0;
  for (const FieldDef& f : def.fields()) {
    const std::size_t size = fieldTypeSize(f.type);
    for (std::size_t e = 0; e < f.elementCount(); ++e) {
      std::uint8_t* p = payload + f.wire_offset + e * size;
      std::uint64_t bits = 0;
      switch (f.type) {
        case FieldType::kUint8: bits = (37 * k + 11 * e + 5) % 256; break;
        case FieldType::kInt8: bits = std::uint8_t(std::int8_t(int((37 * k + 11 * e + 5) % 256) - 128)); break;
        case FieldType::kUint16: bits = (40503 * k + 77 * e + 3) % 65536; break;
        case FieldType::kInt16: bits = std::uint16_t(std::int16_t(int((40503 * k + 77 * e + 3) % 65536) - 32768)); break;
        case FieldType::kUint32: bits = std::uint32_t(2654435761u * (k + 1) + e); break;
        case FieldType::kInt32: bits = std::uint32_t(-std::int32_t((2654435761u * (k + 1) + e) % 2000000000u)); break;
        case FieldType::kUint64: bits = 0xF000000000000000ull + 1000000000007ull * k + e; break;
        case FieldType::kInt64: bits = std::uint64_t(-std::int64_t(1000000000000007ll * std::int64_t(k + 1) + std::int64_t(e))); break;
        case FieldType::kFloat: {
          const float v = float(0.1 * double(k + 1) - 2.5 * double(e) - 1.0);
          std::uint32_t b;
          std::memcpy(&b, &v, 4);
          bits = b;
          break;
        }
        case FieldType::kDouble: {
          const double v = 0.1 * double(k + 1) - 2.5 * double(e);
          std::memcpy(&bits, &v, 8);
          break;
        }
        case FieldType::kChar: {
          const std::string text = "voxplore " + def.name();
          bits = e < text.size() && e + 1 < f.elementCount() ? std::uint8_t(text[e]) : 0;
          break;
        }
      }
      for (std::size_t b = 0; b < size; ++b) p[b] = std::uint8_t(bits >> (8 * b));
    }
    ++k;
  }
}

SigningKey keyFromHex(const std::string& hex) {
  const auto k = SigningKey::fromHex(hex);
  if (!k) throw voxplore::InvalidArgument("--key: 64 hexadecimal digits expected");
  return *k;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 3) {
      std::cerr << "usage: mavlink_interop write|read FILE [--key HEX]\n";
      return 2;
    }
    const std::string mode = argv[1], path = argv[2];
    SigningKey key;
    key.secret.fill(0x42);  // the key both sides use unless --key says otherwise
    for (int i = 3; i + 1 < argc; i += 2)
      if (std::string(argv[i]) == "--key") key = keyFromHex(argv[i + 1]);
    if (mode == "write") {
      std::vector<std::uint8_t> out;
      FrameWriter writer(1, 191);
      for (const MessageDef* def : standardMessages()) {
        std::uint8_t payload[kMaxPayload] = {};
        fillPayload(*def, payload);
        Frame f;
        f.seq = writer.nextSeq();
        f.sysid = 1;
        f.compid = 191;
        std::memcpy(f.payload.data(), payload, kMaxPayload);
        const auto bytes = writer.write(*def, payload);
        out.insert(out.end(), bytes.begin(), bytes.end());
        std::cout << frameJson(f, *def, true) << "\n";
      }
      // Two signed frames, link 7, at a fixed time (2026-12-01 00:00:00 UTC).
      FrameWriter signer(1, 191);
      const std::uint64_t unix_us = 1796083200ull * 1000000ull;
      signer.enableSigning(key, 7, [unix_us] { return unix_us; });
      for (const MessageDef* def : {&Heartbeat::def(), &Odometry::def()}) {
        std::uint8_t payload[kMaxPayload] = {};
        fillPayload(*def, payload);
        Frame f;
        f.seq = signer.nextSeq();
        f.sysid = 1;
        f.compid = 191;
        f.is_signed = true;
        f.link_id = 7;
        std::memcpy(f.payload.data(), payload, kMaxPayload);
        const auto bytes = signer.write(*def, payload);
        f.timestamp = readLe(bytes.data() + bytes.size() - 12, 6);
        out.insert(out.end(), bytes.begin(), bytes.end());
        std::cout << frameJson(f, *def, true) << "\n";
      }
      std::ofstream file(path, std::ios::binary);
      file.write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
      if (!file) throw voxplore::Error("cannot write " + path);
      return 0;
    }
    if (mode == "defs") {
      for (const MessageDef* def : standardMessages()) {
        std::cout << "{\"name\":" << jsonString(def->name()) << ",\"id\":" << def->id() << ",\"crc_extra\":" << int(def->crcExtra())
                  << ",\"min_length\":" << def->minLength() << ",\"max_length\":" << def->maxLength() << ",\"fields\":[";
        for (std::size_t i = 0; i < def->fields().size(); ++i) {
          const FieldDef& f = def->fields()[i];
          std::cout << (i ? "," : "") << "[" << jsonString(f.name) << "," << jsonString(fieldTypeName(f.type)) << "," << f.array_length
                    << "," << (f.extension ? "true" : "false") << "]";
        }
        std::cout << "]}\n";
      }
      return 0;
    }
    if (mode == "read") {
      std::ifstream file(path, std::ios::binary);
      if (!file) throw voxplore::Error("cannot read " + path);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
      FrameParser parser;
      parser.enableSigning(key, false);
      parser.push(bytes.data(), bytes.size(), [](const Frame& f) {
        const MessageDef* def = MessageSet::standard().find(f.msgid);
        std::cout << frameJson(f, *def, true) << "\n";  // a signed frame only arrives verified
      });
      const ParserStats& s = parser.stats();
      std::cerr << "frames " << s.frames << " signed " << s.signed_frames << " bad_checksums " << s.bad_checksums
                << " bad_signatures " << s.bad_signatures << " replayed " << s.replayed << " unknown " << s.unknown_ids
                << " garbage_bytes " << s.garbage_bytes << "\n";
      return 0;
    }
    std::cerr << "mavlink_interop: unknown mode '" << mode << "'; known: write, read\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mavlink_interop: " << e.what() << "\n";
    return 1;
  }
}
