#include "voxplore/core/map_config.hpp"

#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"

namespace voxplore {
namespace {
template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "map." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}
}  // namespace

void MapConfig::validate() const {
  if (!box_min_W.allFinite()) bad("box_min_W", box_min_W.transpose(), "finite coordinates");
  if (!box_max_W.allFinite()) bad("box_max_W", box_max_W.transpose(), "finite coordinates");
  if (!(resolution_m >= 0.005 && resolution_m <= 10.0)) bad("resolution_m", resolution_m, "[0.005, 10] m");
  for (int a = 0; a < 3; ++a)
    if (!(box_max_W[a] - box_min_W[a] >= resolution_m * (1.0 - 1e-9)))
      bad("box_max_W", box_max_W.transpose(), "each coordinate at least one voxel above box_min_W");
  if (!(truncation_voxels >= 1.0 && truncation_voxels <= 20.0))
    bad("truncation_voxels", truncation_voxels, "[1, 20] voxels");
  if (weight_cap < 1 || weight_cap > 65535) bad("weight_cap", weight_cap, "1 .. 65535");
  // Per axis at most 2^14 voxels: squared voxel distances of three axes stay below 2^31 (the
  // distance field's int32 arithmetic); in all below 2^32 (the planner's uint32 voxel indices).
  double n = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double na = std::ceil((box_max_W[a] - box_min_W[a]) / resolution_m - 1e-9);
    if (na > kMaxVoxelsPerAxis) {
      std::ostringstream os;
      os << "a value giving at most " << kMaxVoxelsPerAxis << " voxels per axis (axis " << a << " has " << na << ")";
      bad("resolution_m", resolution_m, os.str().c_str());
    }
    n *= na;
  }
  if (n > kMaxVoxels) {
    std::ostringstream os;
    os << "a value giving at most 4e9 voxels for the box (it gives " << n << ")";
    bad("resolution_m", resolution_m, os.str().c_str());
  }
}

}  // namespace voxplore
