// MCAP recordings (the MCAP format, version 0: https://mcap.dev/spec): a file of schemas,
// channels and time-stamped messages that Foxglove and the MCAP tools open. The writer puts
// the messages in chunks (zstd-compressed by default) with the CRC-32 of their uncompressed
// records and per-channel message indexes, and
// closes the file with a data-end record (the data section's CRC), a summary (schemas,
// channels, statistics, chunk indexes), summary offsets and the footer (the summary's CRC),
// so that readers find every channel and message without scanning the file.
//
// Nothing is seen half written: the file grows as "<path>.tmp" and is renamed to `path` once
// the footer is written (close(), or the destructor). Memory is bounded by one chunk plus one
// chunk index per chunk written.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace voxplore::viz {

struct McapWriterOptions {
  std::string profile;               ///< the MCAP profile ("" for none: JSON messages need none)
  std::string library = "voxplore";  ///< written in the header
  /// A chunk is closed once its records reach this size; [1 KiB, 64 MiB].
  std::size_t chunk_bytes = std::size_t{1} << 20;
  /// Chunk compression: "zstd" (Foxglove, Lichtblick and the MCAP tools read it) or "" (none).
  std::string compression = "zstd";
  int zstd_level = 3;  ///< [1, 19]
};

struct McapWriterStats {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t bytes = 0;  ///< of the file so far
  std::uint64_t uncompressed_chunk_bytes = 0;  ///< the chunks' records before compression
};

class McapWriter {
 public:
  /// Opens "<path>.tmp" and writes the magic and the header. Throws InvalidArgument for bad
  /// options, Error naming the file when it cannot be created.
  explicit McapWriter(const std::string& path, const McapWriterOptions& options = {});
  /// Closes the file as close() does; an error is swallowed (the temporary file is removed).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (ids from 1); `encoding` e.g. "jsonschema", `data` its text. Throws Error after
  /// close() or past 65 535 schemas.
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, std::string_view data);
  /// A channel (ids from 0) of a schema added before (0: no schema); `message_encoding` e.g.
  /// "json". Throws InvalidArgument for an unknown schema, Error past 65 535 channels.
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message of a channel added before; times in nanoseconds. Throws InvalidArgument for
  /// an unknown channel, Error when the file cannot be written.
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::string_view data);

  /// Writes the last chunk, the data end, the summary and the footer, and renames the file
  /// into place. Idempotent. Throws Error naming the file when writing or renaming fails
  /// (the temporary file is removed).
  void close();
  bool closed() const { return closed_; }
  const McapWriterStats& stats() const { return stats_; }
  const std::string& path() const { return path_; }

 private:
  struct SchemaRecord {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct ChannelRecord {
    std::uint16_t id, schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
    std::uint64_t messages = 0;
    std::uint32_t sequence = 0;
  };
  struct ChunkIndex {
    std::uint64_t start_ns, end_ns, offset, length;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length, records_size, compressed_size;
  };

  static std::string schemaRecord(const SchemaRecord& s);
  static std::string channelRecord(const ChannelRecord& ch);
  void flushChunk();
  void emit(const std::string& bytes, bool data_section = true);
  void fail(const std::string& what);

  std::string path_, tmp_path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<SchemaRecord> schemas_;
  std::vector<ChannelRecord> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  // The open chunk: its records, its time span, and per channel (log time, offset) pairs.
  std::string chunk_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t message_start_ns_ = 0, message_end_ns_ = 0;
  McapWriterStats stats_;
};

}  // namespace voxplore::viz
