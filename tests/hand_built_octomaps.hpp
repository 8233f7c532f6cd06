// Hand-built OctoMaps for the NBVP and AEP tests.
#pragma once

#include "voxplore/planning/octomap_view.hpp"

namespace voxplore::testing {

/// Sets the OctoMap voxels whose centres lie in [lo, hi) to `s`.
inline void fillOcto(OctomapView& view, const Vec3& lo, const Vec3& hi, OctoCell s) {
  const double r = view.resolution();
  for (double x = view.voxelCentre(lo).x(); x < hi.x(); x += r)
    for (double y = view.voxelCentre(lo).y(); y < hi.y(); y += r)
      for (double z = view.voxelCentre(lo).z(); z < hi.z(); z += r) view.setCell(Vec3(x, y, z), s);
}

}  // namespace voxplore::testing
