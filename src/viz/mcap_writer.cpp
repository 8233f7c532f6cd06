#include "voxplore/viz/mcap_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <zstd.h>

#include "voxplore/core/crc32.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::viz {

namespace {

// Record opcodes and the magic (MCAP spec, "Records").
constexpr std::uint8_t kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
                       kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B,
                       kSummaryOffset = 0x0E, kDataEnd = 0x0F;
constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Little-endian primitives, strings (u32 length + bytes), maps (u32 byte length + entries).
void u8(std::string& o, std::uint8_t v) { o.push_back(static_cast<char>(v)); }
template <typename T>
void le(std::string& o, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) o.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
}
void str(std::string& o, std::string_view s) {
  le<std::uint32_t>(o, static_cast<std::uint32_t>(s.size()));
  o.append(s.data(), s.size());
}
void record(std::string& o, std::uint8_t opcode, const std::string& content) {
  u8(o, opcode);
  le<std::uint64_t>(o, content.size());
  o += content;
}
void stringMap(std::string& o, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& kv : m) {
    str(body, kv.first);
    str(body, kv.second);
  }
  le<std::uint32_t>(o, static_cast<std::uint32_t>(body.size()));
  o += body;
}

}  // namespace

std::string McapWriter::schemaRecord(const SchemaRecord& s) {
  std::string c, r;
  le<std::uint16_t>(c, s.id);
  str(c, s.name);
  str(c, s.encoding);
  str(c, s.data);
  record(r, kSchema, c);
  return r;
}

std::string McapWriter::channelRecord(const ChannelRecord& ch) {
  std::string c, r;
  le<std::uint16_t>(c, ch.id);
  le<std::uint16_t>(c, ch.schema_id);
  str(c, ch.topic);
  str(c, ch.message_encoding);
  stringMap(c, ch.metadata);
  record(r, kChannel, c);
  return r;
}

McapWriter::McapWriter(const std::string& path, const McapWriterOptions& options)
    : path_(path), tmp_path_(path + ".tmp"), options_(options) {
  if (path.empty()) throw InvalidArgument("mcap: the recording's path is empty");
  if (options.chunk_bytes < 1024 || options.chunk_bytes > (std::size_t{64} << 20))
    throw InvalidArgument("mcap: chunk_bytes " + std::to_string(options.chunk_bytes) + " outside [1024, 67108864]");
  if (options.compression != "" && options.compression != "zstd")
    throw InvalidArgument("mcap: compression '" + options.compression + "' is not one of zstd, (none)");
  if (options.zstd_level < 1 || options.zstd_level > 19)
    throw InvalidArgument("mcap: zstd_level " + std::to_string(options.zstd_level) + " outside [1, 19]");
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (!file_) throw Error("mcap: cannot create " + tmp_path_ + ": " + std::strerror(errno));
  std::string head(kMagic, sizeof kMagic);
  std::string h;
  str(h, options_.profile);
  str(h, options_.library);
  record(head, kHeader, h);
  emit(head);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // close() removed the temporary file; a destructor has no one to tell.
  }
}

void McapWriter::fail(const std::string& what) {
  const std::string reason = std::strerror(errno);
  if (file_) std::fclose(file_);
  file_ = nullptr;
  closed_ = true;
  std::remove(tmp_path_.c_str());
  throw Error("mcap: " + what + " " + tmp_path_ + ": " + reason);
}

void McapWriter::emit(const std::string& bytes, bool data_section) {
  if (!file_) throw Error("mcap: " + path_ + " is closed");
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("cannot write");
  if (data_section) data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
  stats_.bytes = offset_;
}

std::uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding, std::string_view data) {
  if (closed_) throw Error("mcap: " + path_ + " is closed");
  if (schemas_.size() >= 65535) throw Error("mcap: more than 65535 schemas in " + path_);
  SchemaRecord s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, std::string(data)};
  // In the open chunk, so that a reader streaming the file meets it before its messages.
  chunk_ += schemaRecord(s);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  if (closed_) throw Error("mcap: " + path_ + " is closed");
  if (schema_id > schemas_.size())
    throw InvalidArgument("mcap: channel " + topic + " names schema " + std::to_string(schema_id) + ", not added");
  if (channels_.size() >= 65535) throw Error("mcap: more than 65535 channels in " + path_);
  ChannelRecord ch;
  ch.id = static_cast<std::uint16_t>(channels_.size());
  ch.schema_id = schema_id;
  ch.topic = topic;
  ch.message_encoding = message_encoding;
  ch.metadata = metadata;
  chunk_ += channelRecord(ch);
  channels_.push_back(std::move(ch));
  return channels_.back().id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::string_view data) {
  if (closed_) throw Error("mcap: " + path_ + " is closed");
  if (channel_id >= channels_.size())
    throw InvalidArgument("mcap: message on channel " + std::to_string(channel_id) + ", not added");
  ChannelRecord& ch = channels_[channel_id];
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  u8(chunk_, kMessage);
  le<std::uint64_t>(chunk_, 2 + 4 + 8 + 8 + data.size());
  le<std::uint16_t>(chunk_, channel_id);
  le<std::uint32_t>(chunk_, ch.sequence++);
  le<std::uint64_t>(chunk_, log_time_ns);
  le<std::uint64_t>(chunk_, publish_time_ns);
  chunk_.append(data.data(), data.size());
  ++ch.messages;
  if (!chunk_has_messages_) {
    chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  if (stats_.messages == 0) message_start_ns_ = message_end_ns_ = log_time_ns;
  message_start_ns_ = std::min(message_start_ns_, log_time_ns);
  message_end_ns_ = std::max(message_end_ns_, log_time_ns);
  ++stats_.messages;
  if (chunk_.size() >= options_.chunk_bytes) flushChunk();
}

void McapWriter::flushChunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci{};
  ci.start_ns = chunk_has_messages_ ? chunk_start_ns_ : 0;
  ci.end_ns = chunk_has_messages_ ? chunk_end_ns_ : 0;
  ci.offset = offset_;
  ci.records_size = chunk_.size();
  std::string packed;
  if (options_.compression == "zstd") {
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) throw Error(std::string("mcap: zstd: ") + ZSTD_getErrorName(n));
    packed.resize(n);
  }
  const std::string& records = options_.compression.empty() ? chunk_ : packed;
  ci.compressed_size = records.size();
  std::string c;
  le<std::uint64_t>(c, ci.start_ns);
  le<std::uint64_t>(c, ci.end_ns);
  le<std::uint64_t>(c, chunk_.size());                        // uncompressed size
  le<std::uint32_t>(c, crc32(chunk_.data(), chunk_.size()));  // uncompressed CRC
  str(c, options_.compression);
  le<std::uint64_t>(c, records.size());
  c += records;
  stats_.uncompressed_chunk_bytes += chunk_.size();
  std::string rec;
  record(rec, kChunk, c);
  ci.length = rec.size();
  emit(rec);
  // One message index per channel of the chunk, after it, sorted by log time (stable: equal
  // times keep their order in the chunk).
  const std::uint64_t index_start = offset_;
  for (auto& [id, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string m;
    le<std::uint16_t>(m, id);
    le<std::uint32_t>(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& e : entries) {
      le<std::uint64_t>(m, e.first);
      le<std::uint64_t>(m, e.second);
    }
    ci.index_offsets[id] = offset_;
    std::string r;
    record(r, kMessageIndex, m);
    emit(r);
  }
  ci.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunks;
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::close() {
  if (closed_) return;
  flushChunk();
  std::string de;
  std::string crc;
  le<std::uint32_t>(crc, data_crc_);
  record(de, kDataEnd, crc);
  emit(de, false);

  // The summary: schemas, channels, statistics, chunk indexes; each group's place follows it.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t opcode, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({opcode, summary_start + summary.size(), records.size()});
    summary += records;
  };
  std::string g;
  for (const SchemaRecord& s : schemas_) g += schemaRecord(s);
  group(kSchema, g);
  g.clear();
  for (const ChannelRecord& ch : channels_) g += channelRecord(ch);
  group(kChannel, g);
  g.clear();
  {
    std::string c;
    le<std::uint64_t>(c, stats_.messages);
    le<std::uint16_t>(c, static_cast<std::uint16_t>(schemas_.size()));
    le<std::uint32_t>(c, static_cast<std::uint32_t>(channels_.size()));
    le<std::uint32_t>(c, 0);  // attachments
    le<std::uint32_t>(c, 0);  // metadata
    le<std::uint32_t>(c, static_cast<std::uint32_t>(chunk_indexes_.size()));
    le<std::uint64_t>(c, message_start_ns_);
    le<std::uint64_t>(c, message_end_ns_);
    std::string counts;
    for (const ChannelRecord& ch : channels_) {
      le<std::uint16_t>(counts, ch.id);
      le<std::uint64_t>(counts, ch.messages);
    }
    le<std::uint32_t>(c, static_cast<std::uint32_t>(counts.size()));
    c += counts;
    record(g, kStatistics, c);
  }
  group(kStatistics, g);
  g.clear();
  for (const ChunkIndex& ci : chunk_indexes_) {
    std::string c;
    le<std::uint64_t>(c, ci.start_ns);
    le<std::uint64_t>(c, ci.end_ns);
    le<std::uint64_t>(c, ci.offset);
    le<std::uint64_t>(c, ci.length);
    std::string offs;
    for (const auto& [id, off] : ci.index_offsets) {
      le<std::uint16_t>(offs, id);
      le<std::uint64_t>(offs, off);
    }
    le<std::uint32_t>(c, static_cast<std::uint32_t>(offs.size()));
    c += offs;
    le<std::uint64_t>(c, ci.index_length);
    str(c, options_.compression);
    le<std::uint64_t>(c, ci.compressed_size);
    le<std::uint64_t>(c, ci.records_size);
    record(g, kChunkIndex, c);
  }
  group(kChunkIndex, g);
  const std::uint64_t offsets_start = summary_start + summary.size();
  for (const Group& gr : groups) {
    std::string c;
    u8(c, gr.opcode);
    le<std::uint64_t>(c, gr.start);
    le<std::uint64_t>(c, gr.length);
    record(summary, kSummaryOffset, c);
  }
  // The footer: the summary's CRC covers it from its first byte through summary_offset_start.
  std::string footer;
  u8(footer, kFooter);
  le<std::uint64_t>(footer, 8 + 8 + 4);
  le<std::uint64_t>(footer, summary.empty() ? 0 : summary_start);
  le<std::uint64_t>(footer, groups.empty() ? 0 : offsets_start);
  std::uint32_t summary_crc = crc32(summary.data(), summary.size());
  summary_crc = crc32(footer.data(), footer.size(), summary_crc);
  le<std::uint32_t>(footer, summary_crc);
  footer.append(kMagic, sizeof kMagic);
  emit(summary, false);
  emit(footer, false);

  if (std::fflush(file_) != 0) fail("cannot write");
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    fail("cannot close");
  }
  file_ = nullptr;
  closed_ = true;
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp_path_.c_str());
    throw Error("mcap: cannot rename " + tmp_path_ + " to " + path_ + ": " + reason);
  }
}

}  // namespace voxplore::viz
