#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/world/box_world.hpp"
#include "voxplore/core/crc32.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"

using namespace voxplore;

namespace {

OccupancyMap exploredRoom() {
  sim::BoxWorld world(sim::Aabb{Vec3(-1.53, -1.21, 0.0), Vec3(1.47, 1.29, 2.4)});
  world.addSolid(sim::Aabb{Vec3(0.2, -0.3, 0.0), Vec3(0.7, 0.4, 0.9)});
  MapConfig c;
  c.box_min_W = Vec3(-2.0, -1.6, -0.3);
  c.box_max_W = Vec3(2.0, 1.6, 2.7);
  c.resolution_m = 0.1;
  c.frontier_requires_no_occupied_neighbour = true;
  OccupancyMap map(c);
  const PinholeCamera cam(CameraConfig::flybo());
  DepthIntegrator integrator(cam);
  for (int y = 0; y < 5; ++y) {
    const Transform T = cameraPose(Vec3(-0.6, 0.1 * y, 1.2), 1.2 * y, 0.2 * (y - 2));
    integrator.integrate(world.render(cam, T), T, map);
  }
  return map;
}

std::string bytesOf(const OccupancyMap& m) {
  std::ostringstream os;
  saveMap(m, os);
  return os.str();
}

std::string expectFormatError(const std::string& bytes) {
  std::istringstream is(bytes);
  try {
    loadMap(is);
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "a bad map file was accepted";
  return {};
}

}  // namespace

TEST(MapIo, SaveLoadRoundTripsBitForBit) {
  const OccupancyMap map = exploredRoom();
  ASSERT_GT(map.numOccupied(), 500u);
  ASSERT_GT(map.numFrontiers(), 100u);
  const std::string bytes = bytesOf(map);
  EXPECT_EQ(bytes.size(), 8 + 4 + 6 * 8 + 8 + 8 + 4 + 3 + 12 + 8 + map.numVoxels() * 6 + 4);
  std::istringstream is(bytes);
  const OccupancyMap back = loadMap(is);
  EXPECT_EQ(bytesOf(back), bytes);
  ASSERT_EQ(back.numVoxels(), map.numVoxels());
  EXPECT_EQ(back.dims(), map.dims());
  EXPECT_EQ(back.config().frontier_requires_no_occupied_neighbour, true);
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    const Voxel &a = map.voxel(i), &b = back.voxel(i);
    ASSERT_EQ(a.weight, b.weight);
    ASSERT_EQ(a.state, b.state);
    ASSERT_EQ(a.flags & kFrontierFlag, b.flags & kFrontierFlag);
    if (a.weight) {
      ASSERT_EQ(a.tsdf, b.tsdf);
    }
  }
  EXPECT_EQ(back.numFree(), map.numFree());
  EXPECT_EQ(back.numOccupied(), map.numOccupied());
  EXPECT_EQ(back.numFrontiers(), map.numFrontiers());
  EXPECT_EQ(back.frontierIndices(), map.frontierIndices());
}

TEST(MapIo, TheDepthPixelPolicyRoundTripsAndVersionOneFilesAreStillRead) {
  OccupancyMap map = exploredRoom();
  for (const DepthPixelPolicy policy : {DepthPixelPolicy{false, true}, DepthPixelPolicy{true, false},
                                        DepthPixelPolicy::realSensor(), DepthPixelPolicy::simulator()}) {
    MapConfig c = map.config();
    c.depth_pixels = policy;
    OccupancyMap m(c);
    std::istringstream is(bytesOf(m));
    EXPECT_EQ(loadMap(is).config().depth_pixels, policy);
  }
  // The same map as version 1 wrote it: one no_return_is_far byte where version 2 has the
  // policy's two (offset 8 + 4 + 48 + 8 + 8 + 4 = 80), and its own checksum.
  const std::string v2 = bytesOf(map);
  ASSERT_EQ(v2[8], 2);
  for (const char far : {'\1', '\0'}) {
    std::string v1 = v2.substr(0, 80) + far + v2.substr(82, v2.size() - 4 - 82);
    v1[8] = 1;
    const std::uint32_t sum = crc32(reinterpret_cast<const unsigned char*>(v1.data()), v1.size());
    v1.append(reinterpret_cast<const char*>(&sum), 4);
    std::istringstream is(v1);
    const OccupancyMap back = loadMap(is);
    EXPECT_EQ(back.config().depth_pixels, far ? DepthPixelPolicy::simulator() : DepthPixelPolicy::realSensor());
    EXPECT_EQ(back.config().frontier_requires_no_occupied_neighbour, true);
    ASSERT_EQ(back.numVoxels(), map.numVoxels());
    EXPECT_EQ(back.numOccupied(), map.numOccupied());
    EXPECT_EQ(back.frontierIndices(), map.frontierIndices());
  }
}

TEST(MapIo, FileRoundTrip) {
  const OccupancyMap map = exploredRoom();
  const std::string path = ::testing::TempDir() + "voxplore_map_io_test.vxm";
  saveMap(map, path);
  const OccupancyMap back = loadMap(path);
  EXPECT_EQ(bytesOf(back), bytesOf(map));
  std::remove(path.c_str());
  EXPECT_THROW(loadMap(path), Error);  // missing file
  EXPECT_THROW(saveMap(map, "/nonexistent-dir/x.vxm"), Error);
}

TEST(MapIo, EveryFlippedByteIsDetected) {
  const OccupancyMap map = exploredRoom();
  const std::string bytes = bytesOf(map);
  // Every header byte, then a stride through the voxels, and the checksum itself.
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < 120; ++i) where.push_back(i);
  for (std::size_t i = 120; i < bytes.size(); i += 997) where.push_back(i);
  for (std::size_t i = bytes.size() - 4; i < bytes.size(); ++i) where.push_back(i);
  for (const std::size_t i : where) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    const std::string msg = expectFormatError(bad);
    EXPECT_FALSE(msg.empty()) << "flip at byte " << i;
  }
  std::string bad = bytes;
  bad[bytes.size() / 2] = static_cast<char>(bad[bytes.size() / 2] ^ 0x01);
  EXPECT_NE(expectFormatError(bad).find("checksum"), std::string::npos);
}

TEST(MapIo, TruncatedOrForeignFilesAreRefusedWithAReason) {
  const std::string bytes = bytesOf(exploredRoom());
  EXPECT_NE(expectFormatError(bytes.substr(0, 5)).find("truncated"), std::string::npos);
  EXPECT_NE(expectFormatError(bytes.substr(0, 60)).find("truncated"), std::string::npos);
  EXPECT_NE(expectFormatError(bytes.substr(0, bytes.size() - 1000)).find("truncated"), std::string::npos);
  EXPECT_NE(expectFormatError(bytes + "x").find("does not match"), std::string::npos);
  EXPECT_NE(expectFormatError("PK\x03\x04 this is a zip file, not a map....").find("magic"), std::string::npos);
  std::string v3 = bytes;
  v3[8] = 3;
  EXPECT_NE(expectFormatError(v3).find("version 3 is not supported (this build reads 1 and 2)"), std::string::npos);
  EXPECT_FALSE(expectFormatError("").empty());
}

TEST(MapIo, PlyExportWritesTheSelectedVoxels) {
  const OccupancyMap map = exploredRoom();
  const std::string path = ::testing::TempDir() + "voxplore_map_io_test.ply";
  EXPECT_EQ(writeVoxelsPly(map, VoxelSelection::kOccupied, path), map.numOccupied());
  std::ifstream f(path, std::ios::binary);
  std::string header, line;
  while (std::getline(f, line)) {
    header += line + "\n";
    if (line == "end_header") break;
  }
  EXPECT_NE(header.find("element vertex " + std::to_string(map.numOccupied())), std::string::npos);
  const std::streampos body = f.tellg();
  f.seekg(0, std::ios::end);
  EXPECT_EQ(static_cast<std::size_t>(f.tellg() - body), map.numOccupied() * 15);
  EXPECT_EQ(writeVoxelsPly(map, VoxelSelection::kFrontier, path), map.numFrontiers());
  EXPECT_EQ(writeVoxelsPly(map, VoxelSelection::kFree, path), map.numFree());
  std::remove(path.c_str());
}

TEST(MapIo, AHeaderCannotMakeTheReaderAllocateAGridTheFileDoesNotHold) {
  // A valid header and checksum around 10 voxels, whose box and resolution say 1575³ voxels
  // (3.9e9, within the map's limits: 31 GB). The grid is compared with the voxels present
  // before it is allocated.
  std::string f("VXPLRMAP", 8);
  const auto put = [&f](const auto& v) { f.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(std::uint32_t{1});
  for (int a = 0; a < 3; ++a) put(0.0);
  for (int a = 0; a < 3; ++a) put(1575.0);
  put(1.0);   // resolution_m
  put(3.0);   // truncation_voxels
  put(std::int32_t{1000});
  put(std::uint8_t{1});
  put(std::uint8_t{1});
  put(std::int32_t{1});
  put(std::int32_t{1});
  put(std::int32_t{10});
  put(std::uint64_t{10});
  for (int i = 0; i < 10; ++i) {
    put(0.5f);
    put(std::uint16_t{1});
  }
  put(crc32(f.data(), f.size()));
  EXPECT_NE(expectFormatError(f).find("grid does not match its box and resolution"), std::string::npos);
}

TEST(MapIo, GridsAreLimitedPerAxisAndInAll) {
  MapConfig c;
  c.box_min_W = Vec3(0, 0, 0);
  c.box_max_W = Vec3(1639, 1, 1);  // 16390 voxels along x at 0.1 m
  c.resolution_m = 0.1;
  try {
    c.validate();
    FAIL() << "a grid of 16390 voxels along x was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("at most 16384 voxels per axis (axis 0 has 16390)"), std::string::npos)
        << e.what();
  }
  c.box_max_W = Vec3(1638.4, 1, 1);
  EXPECT_NO_THROW(c.validate());
  c.box_max_W = Vec3(1600, 1600, 160);  // 16000 × 16000 × 1600 voxels
  try {
    c.validate();
    FAIL() << "4.1e11 voxels were accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("at most 4e9 voxels for the box (it gives 4.096e+11)"), std::string::npos)
        << e.what();
  }
}
