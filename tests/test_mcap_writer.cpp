// The MCAP writer, read back by the suite's own reading of the format (mcap_read.hpp): every
// record where the specification puts it, the CRCs, the indexes pointing at the messages,
// the statistics, and the file appearing only once complete.
#include <gtest/gtest.h>

#include <filesystem>

#include "mcap_read.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/viz/mcap_writer.hpp"

namespace fs = std::filesystem;
using voxplore::viz::McapWriter;
using voxplore::viz::McapWriterOptions;

namespace {

std::string tempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("voxplore_mcap_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

}  // namespace

class McapWriterChunks : public ::testing::TestWithParam<std::string> {};

TEST_P(McapWriterChunks, ChunksIndexesStatisticsAndCrcsReadBack) {
  const std::string compression = GetParam();
  const std::string path = tempPath("three_channels_" + compression + ".mcap");
  McapWriterOptions o;
  o.chunk_bytes = 4096;  // many chunks
  o.compression = compression;
  {
    McapWriter w(path, o);
    const auto s1 = w.addSchema("foxglove.FrameTransforms", "jsonschema", R"({"type":"object"})");
    const auto s2 = w.addSchema("voxplore.Status", "jsonschema", R"({"type":"object"})");
    EXPECT_EQ(s1, 1);
    EXPECT_EQ(s2, 2);
    const auto a = w.addChannel(s1, "/tf", "json");
    const auto b = w.addChannel(s2, "/status", "json", {{"rate_hz", "2"}});
    const auto c = w.addChannel(0, "/raw", "");  // no schema
    EXPECT_EQ(a, 0);
    EXPECT_EQ(c, 2);
    for (int i = 0; i < 1000; ++i) {
      const std::uint64_t t = 1'000'000'000ull + 10'000'000ull * i;
      w.write(a, t, t, "{\"i\":" + std::to_string(i) + "}");
      if (i % 10 == 0) w.write(b, t, t + 1, std::string(100, 's'));
      if (i % 100 == 0) w.write(c, t, t, std::string("\0\x01\x02", 3));
    }
    EXPECT_TRUE(fs::exists(path + ".tmp"));
    EXPECT_FALSE(fs::exists(path)) << "not seen before it is complete";
    w.close();
    EXPECT_EQ(w.stats().messages, 1110u);
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const voxplore::test::McapFile f = voxplore::test::readMcap(path);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.library, "voxplore");
  EXPECT_EQ(f.profile, "");
  ASSERT_EQ(f.schemas.size(), 2u);
  EXPECT_EQ(f.schemas.at(1).name, "foxglove.FrameTransforms");
  ASSERT_EQ(f.channels.size(), 3u);
  EXPECT_EQ(f.channels.at(1).topic, "/status");
  EXPECT_EQ(f.channels.at(1).schema_id, 2);
  ASSERT_EQ(f.messages.size(), 1110u);
  EXPECT_GT(f.chunk_offsets.size(), 10u);
  EXPECT_EQ(f.stat_messages, 1110u);
  EXPECT_EQ(f.stat_chunks, f.chunk_offsets.size());
  EXPECT_EQ(f.stat_counts.at(0), 1000u);
  EXPECT_EQ(f.stat_counts.at(1), 100u);
  EXPECT_EQ(f.stat_counts.at(2), 10u);
  EXPECT_EQ(f.stat_start, 1'000'000'000ull);
  EXPECT_EQ(f.stat_end, 1'000'000'000ull + 10'000'000ull * 999);
  EXPECT_EQ(f.indexed_chunk_offsets, f.chunk_offsets);
  EXPECT_EQ(f.summary_offsets, 4u);  // schemas, channels, statistics, chunk indexes
  // Sequences count per channel; payloads and times as written.
  std::map<std::uint16_t, std::uint32_t> seq;
  for (const auto& m : f.messages) EXPECT_EQ(m.sequence, seq[m.channel]++);
  EXPECT_EQ(f.messages[0].data, "{\"i\":0}");
  EXPECT_EQ(f.messages[1].publish_time, f.messages[1].log_time + 1);
  EXPECT_EQ(f.messages[2].data, std::string("\0\x01\x02", 3));
  // Every message is indexed, once, at its record in its chunk.
  std::size_t indexed = 0;
  for (const auto& [ch, entries] : f.message_index) {
    for (const auto& [t, off] : entries) {
      bool found = false;
      for (const auto& m : f.messages)
        if (m.channel == ch && m.in_chunk == off && m.log_time == t) found = true;
      EXPECT_TRUE(found) << "channel " << ch << " offset " << off;
      ++indexed;
    }
  }
  EXPECT_EQ(indexed, 1110u);
  for (const std::string& c : f.chunk_compressions) EXPECT_EQ(c, compression);
  if (compression == "zstd")
    EXPECT_LT(f.chunk_stored_bytes * 2, f.chunk_records_bytes) << "the repetitive messages compress";
  else
    EXPECT_EQ(f.chunk_stored_bytes, f.chunk_records_bytes);
}

INSTANTIATE_TEST_SUITE_P(Compression, McapWriterChunks, ::testing::Values(std::string("zstd"), std::string("")),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param.empty() ? std::string("none") : i.param; });

TEST(McapWriter, AnEmptyRecordingIsAValidFile) {
  const std::string path = tempPath("empty.mcap");
  { McapWriter w(path); }
  const voxplore::test::McapFile f = voxplore::test::readMcap(path);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.messages.size(), 0u);
  EXPECT_EQ(f.stat_messages, 0u);
  EXPECT_EQ(f.chunk_offsets.size(), 0u);
}

TEST(McapWriter, BadUseIsNamed) {
  EXPECT_THROW(McapWriter("/nonexistent_dir_voxplore/x.mcap"), voxplore::Error);
  McapWriterOptions small;
  small.chunk_bytes = 10;
  EXPECT_THROW(McapWriter(tempPath("small.mcap"), small), voxplore::InvalidArgument);
  McapWriterOptions lz4;
  lz4.compression = "lz4";
  EXPECT_THROW(McapWriter(tempPath("lz4.mcap"), lz4), voxplore::InvalidArgument);
  McapWriterOptions level;
  level.zstd_level = 30;
  EXPECT_THROW(McapWriter(tempPath("level.mcap"), level), voxplore::InvalidArgument);
  McapWriter w(tempPath("bad.mcap"));
  EXPECT_THROW(w.addChannel(3, "/x", "json"), voxplore::InvalidArgument);
  EXPECT_THROW(w.write(0, 0, 0, "x"), voxplore::InvalidArgument);
  try {
    w.write(7, 0, 0, "x");
    FAIL();
  } catch (const voxplore::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("channel 7"), std::string::npos) << e.what();
  }
  w.close();
  EXPECT_THROW(w.addSchema("a", "b", "c"), voxplore::Error);
  w.close();  // idempotent
}
