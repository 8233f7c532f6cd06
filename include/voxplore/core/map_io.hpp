// Saving and loading occupancy maps, and exporting voxels as point clouds.
#pragma once

#include <iosfwd>
#include <string>

#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

/// Current version of the binary map format written by saveMap(). 2: the depth pixel policy
/// (two flags) in place of version 1's no_return_is_far (one); loadMap() reads both.
constexpr std::uint32_t kMapFormatVersion = 2;

/// Binary map file: magic "VXPLRMAP", format version, geometry and settings, the TSDF value
/// and weight of every voxel (states and flags are derived on load), then a CRC-32 of all
/// preceding bytes. Little-endian. Throws Error if the stream cannot be written.
void saveMap(const OccupancyMap& map, std::ostream& out);
void saveMap(const OccupancyMap& map, const std::string& path);

/// Reads a map written by saveMap(). Throws FormatError naming what is wrong for a file that
/// is truncated, has another magic or version, fails its checksum or holds invalid values.
OccupancyMap loadMap(std::istream& in);
OccupancyMap loadMap(const std::string& path);

/// What writeVoxelsPly() exports.
enum class VoxelSelection { kOccupied, kFree, kFrontier };

/// Writes the centres of the selected voxels as a binary PLY point cloud (x, y, z in world
/// metres, colour by selection) that MeshLab and CloudCompare open. Returns the point count.
std::size_t writeVoxelsPly(const OccupancyMap& map, VoxelSelection which, const std::string& path);

}  // namespace voxplore
