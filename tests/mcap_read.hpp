// A reading of MCAP files for the suites, written from the format's specification
// independently of the writer: every record of the file in order, the chunks opened (their
// CRC checked), the data-section and summary CRCs checked, the summary's offsets followed.
// Failures are gtest assertions naming the offset.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <zstd.h>

#include "voxplore/core/crc32.hpp"

namespace voxplore::test {

struct McapMessage {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::string data;
  std::uint64_t chunk_offset;   ///< file offset of its chunk record
  std::uint64_t in_chunk;       ///< offset of its record in the chunk's records
};
struct McapChannel {
  std::uint16_t id, schema_id;
  std::string topic, encoding;
};
struct McapSchema {
  std::uint16_t id;
  std::string name, encoding, data;
};
struct McapFile {
  std::string profile, library;
  std::map<std::uint16_t, McapSchema> schemas;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;
  std::vector<std::uint64_t> chunk_offsets;
  std::vector<std::string> chunk_compressions;
  std::uint64_t chunk_records_bytes = 0;  ///< uncompressed
  std::uint64_t chunk_stored_bytes = 0;   ///< as stored (compressed)
  // From the summary.
  std::uint64_t stat_messages = 0, stat_chunks = 0, stat_start = 0, stat_end = 0;
  std::map<std::uint16_t, std::uint64_t> stat_counts;
  std::vector<std::uint64_t> indexed_chunk_offsets;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> message_index;  // per channel, all chunks
  std::size_t summary_offsets = 0;
  bool ok = false;
};

class McapCursor {
 public:
  McapCursor(const std::string& b, std::size_t pos, std::size_t end) : b_(b), pos_(pos), end_(end) {}
  bool more() const { return pos_ < end_; }
  std::size_t pos() const { return pos_; }
  template <typename T>
  T le() {
    if (pos_ + sizeof(T) > end_) throw std::runtime_error("truncated at " + std::to_string(pos_));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= std::uint64_t(static_cast<unsigned char>(b_[pos_ + i])) << (8 * i);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string bytes(std::size_t n) {
    if (pos_ + n > end_) throw std::runtime_error("truncated at " + std::to_string(pos_));
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string str() { return bytes(le<std::uint32_t>()); }
  void skipTo(std::size_t p) { pos_ = p; }

 private:
  const std::string& b_;
  std::size_t pos_, end_;
};

inline std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Reads and checks the whole file; `ok` is set when everything held.
inline McapFile readMcap(const std::string& path) {
  McapFile out;
  const std::string b = readAll(path);
  const std::string magic("\x89MCAP0\r\n", 8);
  if (b.size() < 16 + 29) {
    ADD_FAILURE() << path << ": " << b.size() << " bytes";
    return out;
  }
  EXPECT_EQ(b.substr(0, 8), magic);
  EXPECT_EQ(b.substr(b.size() - 8), magic);
  try {
    McapCursor c(b, 8, b.size() - 8);
    bool data_end = false;
    std::uint64_t summary_start = 0;
    while (c.more()) {
      const std::size_t at = c.pos();
      const auto op = c.le<std::uint8_t>();
      const auto len = c.le<std::uint64_t>();
      const std::size_t body = c.pos();
      McapCursor r(b, body, body + len);
      if (op == 0x01) {
        EXPECT_EQ(at, 8u) << "the header comes first";
        out.profile = r.str();
        out.library = r.str();
      } else if (op == 0x06) {
        EXPECT_FALSE(data_end);
        out.chunk_offsets.push_back(at);
        r.le<std::uint64_t>();
        r.le<std::uint64_t>();
        const auto usize = r.le<std::uint64_t>();
        const auto ucrc = r.le<std::uint32_t>();
        const std::string compression = r.str();
        out.chunk_compressions.push_back(compression);
        const auto rlen = r.le<std::uint64_t>();
        const std::string stored = r.bytes(rlen);
        // The chunk's records, decompressed; offsets (message indexes) are into them.
        std::string records;
        if (compression.empty()) {
          EXPECT_EQ(rlen, usize);
          records = stored;
        } else if (compression == "zstd") {
          records.resize(usize);
          const std::size_t n = ZSTD_decompress(records.data(), records.size(), stored.data(), stored.size());
          EXPECT_FALSE(ZSTD_isError(n)) << "chunk at " << at;
          EXPECT_EQ(n, usize) << "chunk at " << at;
        } else {
          ADD_FAILURE() << "compression " << compression;
        }
        out.chunk_records_bytes += usize;
        out.chunk_stored_bytes += rlen;
        EXPECT_EQ(voxplore::crc32(records.data(), records.size()), ucrc) << "chunk at " << at;
        const std::size_t rstart = 0;
        McapCursor in(records, 0, records.size());
        while (in.more()) {
          const std::size_t rec = in.pos() - rstart;
          const auto iop = in.le<std::uint8_t>();
          const auto ilen = in.le<std::uint64_t>();
          McapCursor ir(records, in.pos(), in.pos() + ilen);
          if (iop == 0x03) {
            McapSchema s;
            s.id = ir.le<std::uint16_t>();
            s.name = ir.str();
            s.encoding = ir.str();
            s.data = ir.str();
            out.schemas[s.id] = s;
          } else if (iop == 0x04) {
            McapChannel ch;
            ch.id = ir.le<std::uint16_t>();
            ch.schema_id = ir.le<std::uint16_t>();
            ch.topic = ir.str();
            ch.encoding = ir.str();
            out.channels[ch.id] = ch;
          } else if (iop == 0x05) {
            McapMessage m;
            m.channel = ir.le<std::uint16_t>();
            m.sequence = ir.le<std::uint32_t>();
            m.log_time = ir.le<std::uint64_t>();
            m.publish_time = ir.le<std::uint64_t>();
            m.data = ir.bytes(ilen - 22);
            m.chunk_offset = at;
            m.in_chunk = rec;
            EXPECT_TRUE(out.channels.count(m.channel)) << "message before its channel";
            out.messages.push_back(m);
          } else {
            ADD_FAILURE() << "record " << int(iop) << " inside a chunk";
          }
          in.skipTo(in.pos() + ilen);
        }
      } else if (op == 0x07) {
        const auto ch = r.le<std::uint16_t>();
        const auto n = r.le<std::uint32_t>();
        EXPECT_EQ(n % 16, 0u);
        for (std::uint32_t i = 0; i < n / 16; ++i) {
          const auto t = r.le<std::uint64_t>();
          const auto off = r.le<std::uint64_t>();
          out.message_index[ch].emplace_back(t, off);
        }
      } else if (op == 0x0F) {
        EXPECT_EQ(r.le<std::uint32_t>(), voxplore::crc32(b.data(), at)) << "data section CRC";
        data_end = true;
        summary_start = body + len;
      } else if (op == 0x0B) {
        out.stat_messages = r.le<std::uint64_t>();
        r.le<std::uint16_t>();
        r.le<std::uint32_t>();
        r.le<std::uint32_t>();
        r.le<std::uint32_t>();
        out.stat_chunks = r.le<std::uint32_t>();
        out.stat_start = r.le<std::uint64_t>();
        out.stat_end = r.le<std::uint64_t>();
        const auto n = r.le<std::uint32_t>();
        for (std::uint32_t i = 0; i < n / 10; ++i) {
          const auto id = r.le<std::uint16_t>();
          out.stat_counts[id] = r.le<std::uint64_t>();
        }
      } else if (op == 0x08) {
        r.le<std::uint64_t>();
        r.le<std::uint64_t>();
        out.indexed_chunk_offsets.push_back(r.le<std::uint64_t>());
      } else if (op == 0x0E) {
        ++out.summary_offsets;
        const auto gop = r.le<std::uint8_t>();
        const auto gstart = r.le<std::uint64_t>();
        EXPECT_EQ(static_cast<std::uint8_t>(b[gstart]), gop) << "summary offset to its group";
      } else if (op == 0x02) {
        const auto ss = r.le<std::uint64_t>();
        r.le<std::uint64_t>();
        const auto crc = r.le<std::uint32_t>();
        EXPECT_EQ(ss, summary_start);
        EXPECT_EQ(crc, voxplore::crc32(b.data() + ss, body + 16 - ss)) << "summary CRC";
        EXPECT_EQ(body + len, b.size() - 8) << "the footer comes last";
      }
      c.skipTo(body + len);
    }
    EXPECT_TRUE(data_end);
    out.ok = !::testing::Test::HasFailure();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": " << e.what();
  }
  return out;
}

}  // namespace voxplore::test
