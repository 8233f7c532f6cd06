#include "voxplore/core/map_io.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "voxplore/core/crc32.hpp"
#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/grid_geometry.hpp"
#include "voxplore/core/memory_budget.hpp"

namespace voxplore {
namespace {

constexpr char kMagic[8] = {'V', 'X', 'P', 'L', 'R', 'M', 'A', 'P'};

class Writer {
 public:
  template <typename T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the format is little-endian, as every supported target
    buf.insert(buf.end(), b, b + sizeof(T));
  }
  std::vector<unsigned char> buf;
};

class Reader {
 public:
  Reader(const unsigned char* p, std::size_t n) : p_(p), n_(n) {}
  template <typename T>
  T get(const char* what) {
    if (pos_ + sizeof(T) > n_) throw FormatError(std::string("map file is truncated while reading ") + what);
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::size_t pos() const { return pos_; }

 private:
  const unsigned char* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE-754 floats required");

}  // namespace

void saveMap(const OccupancyMap& map, std::ostream& out) {
  const MapConfig& c = map.config();
  Writer w;
  for (char ch : kMagic) w.put(ch);
  w.put<std::uint32_t>(kMapFormatVersion);
  for (int a = 0; a < 3; ++a) w.put<double>(c.box_min_W[a]);
  for (int a = 0; a < 3; ++a) w.put<double>(c.box_max_W[a]);
  w.put<double>(c.resolution_m);
  w.put<double>(c.truncation_voxels);
  w.put<std::int32_t>(c.weight_cap);
  w.put<std::uint8_t>(c.depth_pixels.zero_is_no_return ? 1 : 0);
  w.put<std::uint8_t>(c.depth_pixels.beyond_range_is_no_return ? 1 : 0);
  w.put<std::uint8_t>(c.frontier_requires_no_occupied_neighbour ? 1 : 0);
  for (int a = 0; a < 3; ++a) w.put<std::int32_t>(map.dims()[a]);
  w.put<std::uint64_t>(map.numVoxels());
  w.buf.reserve(w.buf.size() + map.numVoxels() * 6 + 4);
  for (const Voxel& v : map.voxels()) {
    w.put<float>(v.weight == 0 ? 0.0f : v.tsdf);
    w.put<std::uint16_t>(v.weight);
  }
  w.put<std::uint32_t>(crc32(w.buf.data(), w.buf.size()));
  out.write(reinterpret_cast<const char*>(w.buf.data()), static_cast<std::streamsize>(w.buf.size()));
  if (!out) throw Error("saveMap: writing the map stream failed");
}

void saveMap(const OccupancyMap& map, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& f) { saveMap(map, f); });
}

OccupancyMap loadMap(std::istream& in) {
  const std::vector<unsigned char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < sizeof(kMagic) + 8) throw FormatError("map file is truncated: " + std::to_string(buf.size()) + " bytes");
  if (std::memcmp(buf.data(), kMagic, sizeof(kMagic)) != 0) throw FormatError("not a voxplore map file (bad magic)");
  Reader r(buf.data(), buf.size());
  for (std::size_t i = 0; i < sizeof(kMagic); ++i) r.get<char>("magic");
  const auto version = r.get<std::uint32_t>("version");
  if (version != 1 && version != kMapFormatVersion)
    throw FormatError("map file format version " + std::to_string(version) + " is not supported (this build reads 1 and " +
                      std::to_string(kMapFormatVersion) + ")");
  // Checksum before anything else: a flipped byte anywhere is reported as such.
  const std::size_t body = buf.size() - 4;
  std::uint32_t stored;
  std::memcpy(&stored, buf.data() + body, 4);
  MapConfig c;
  for (int a = 0; a < 3; ++a) c.box_min_W[a] = r.get<double>("box_min_W");
  for (int a = 0; a < 3; ++a) c.box_max_W[a] = r.get<double>("box_max_W");
  c.resolution_m = r.get<double>("resolution_m");
  c.truncation_voxels = r.get<double>("truncation_voxels");
  c.weight_cap = r.get<std::int32_t>("weight_cap");
  if (version == 1) {
    // Version 1 held one flag, no_return_is_far: 0 and readings ≥ d_max were both no return
    // (they cleared) or both not.
    const bool no_return_is_far = r.get<std::uint8_t>("no_return_is_far") != 0;
    c.depth_pixels = no_return_is_far ? DepthPixelPolicy::simulator() : DepthPixelPolicy::realSensor();
  } else {
    c.depth_pixels.zero_is_no_return = r.get<std::uint8_t>("depth pixel policy") != 0;
    c.depth_pixels.beyond_range_is_no_return = r.get<std::uint8_t>("depth pixel policy") != 0;
  }
  c.frontier_requires_no_occupied_neighbour = r.get<std::uint8_t>("frontier option") != 0;
  Index3 dims;
  for (int a = 0; a < 3; ++a) dims[a] = r.get<std::int32_t>("dims");
  const auto n = r.get<std::uint64_t>("voxel count");
  if (n > (buf.size() - r.pos()) / 6)
    throw FormatError("map file is truncated: header announces " + std::to_string(n) + " voxels, the file holds " +
                      std::to_string((buf.size() - r.pos()) / 6));
  if (r.pos() + n * 6 + 4 != buf.size())
    throw FormatError("map file size " + std::to_string(buf.size()) + " does not match its header (" +
                      std::to_string(r.pos() + n * 6 + 4) + " bytes expected)");
  if (crc32(buf.data(), body) != stored) throw FormatError("map file is corrupt: checksum mismatch");
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw FormatError(std::string("map file holds invalid settings: ") + e.what());
  }
  // The grid is checked before anything is allocated: a header cannot make us allocate more
  // than the file holds, nor more than the memory limit.
  const GridGeometry grid = GridGeometry::covering(c);
  if (grid.dims() != dims || grid.numVoxels() != n)
    throw FormatError("map file grid does not match its box and resolution");
  requireMemory("the map file's " + std::to_string(n) + " voxels", 2 * n * sizeof(Voxel));
  OccupancyMap map(c);
  std::vector<Voxel> voxels(n);
  for (std::size_t i = 0; i < n; ++i) {
    Voxel& v = voxels[i];
    v.tsdf = r.get<float>("voxels");
    v.weight = r.get<std::uint16_t>("voxels");
    if (!(v.tsdf >= -1.0f && v.tsdf <= 1.0f) || v.weight > c.weight_cap)
      throw FormatError("map file voxel " + std::to_string(i) + " holds an invalid TSDF value or weight");
  }
  map.assignVoxels(std::move(voxels));
  return map;
}

OccupancyMap loadMap(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("loadMap: cannot open '" + path + "'");
  return loadMap(f);
}

std::size_t writeVoxelsPly(const OccupancyMap& map, VoxelSelection which, const std::string& path) {
  std::vector<std::size_t> sel;
  if (which == VoxelSelection::kFrontier) {
    sel = map.frontierIndices();
  } else {
    const VoxelState want = which == VoxelSelection::kOccupied ? VoxelState::kOccupied : VoxelState::kFree;
    for (std::size_t i = 0; i < map.numVoxels(); ++i)
      if (map.voxel(i).state == want) sel.push_back(i);
  }
  const unsigned char rgb[3][3] = {{200, 120, 40}, {60, 160, 220}, {230, 40, 40}};
  const unsigned char* col = rgb[static_cast<int>(which)];
  writeFileAtomically(path, [&](std::ostream& f) {
  f << "ply\nformat binary_little_endian 1.0\ncomment voxplore voxel centres, resolution " << map.resolution()
    << " m\nelement vertex " << sel.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
       "property uchar blue\nend_header\n";
  for (const std::size_t i : sel) {
    const Vec3 p = map.voxelCenter_W(map.indexOf(i));
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    f.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    f.write(reinterpret_cast<const char*>(col), 3);
  }
  });
  return sel.size();
}

}  // namespace voxplore
