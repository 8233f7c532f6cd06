#include "voxplore/core/occupancy_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "voxel_flags.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore {

OccupancyMap::OccupancyMap(const MapConfig& config) : config_(config), grid_(GridGeometry::covering(config)) {
  const Index3& dims = grid_.dims();
  for (int a = 0; a < 3; ++a) block_dims_[a] = (dims[a] + kBlockEdge - 1) / kBlockEdge;
  weight_cap_ = static_cast<std::uint32_t>(config_.weight_cap);
  inv_weight_.assign(weight_cap_ + 2, 0.0f);
  for (std::uint32_t n = 1; n < inv_weight_.size(); ++n) inv_weight_[n] = 1.0f / static_cast<float>(n);
  voxels_.assign(grid_.numVoxels(), Voxel{});
  const std::size_t nb = static_cast<std::size_t>(block_dims_.x()) * block_dims_.y() * block_dims_.z();
  block_frontiers_.assign(nb, 0);
  block_known_.assign(nb, 0);
  block_stamp_.assign(nb, 0);
}

VoxelState OccupancyMap::stateAt(const Vec3& p_W) const {
  if (!p_W.allFinite()) return VoxelState::kUnknown;
  const Index3 ijk = voxelAt(p_W);
  return contains(ijk) ? state(ijk) : VoxelState::kUnknown;
}

double OccupancyMap::exploredVolume_m3() const {
  // thesis eq. 3.3–3.4
  const double r = grid_.resolution();
  return static_cast<double>(num_free_ + num_occupied_) * r * r * r;
}

IndexBox OccupancyMap::blockBox(std::size_t b) const {
  const std::size_t bx = block_dims_.x(), by = block_dims_.y();
  const Index3 bi(static_cast<int>(b % bx), static_cast<int>((b / bx) % by), static_cast<int>(b / (bx * by)));
  IndexBox box;
  box.min = bi * kBlockEdge;
  box.max = (box.min + Index3::Constant(kBlockEdge)).cwiseMin(grid_.dims());
  return box;
}

std::vector<std::size_t> OccupancyMap::frontierIndices() const {
  std::vector<std::size_t> out;
  out.reserve(num_frontiers_);
  // Blocks are visited in z, y, x order of their origin; collect per block then sort so the
  // result does not depend on the block layout.
  for (std::size_t b = 0; b < block_frontiers_.size(); ++b) {
    if (block_frontiers_[b] == 0) continue;
    const IndexBox box = blockBox(b);
    for (int z = box.min.z(); z < box.max.z(); ++z)
      for (int y = box.min.y(); y < box.max.y(); ++y) {
        std::size_t i = linearIndex(Index3(box.min.x(), y, z));
        for (int x = box.min.x(); x < box.max.x(); ++x, ++i)
          if (voxels_[i].flags & kFrontierFlag) out.push_back(i);
      }
  }
  std::sort(out.begin(), out.end());
  return out;
}

IndexBox OccupancyMap::changedRegionSince(std::uint64_t since_version) const {
  IndexBox region;
  region.min = grid_.dims();
  region.max = Index3::Zero();
  if (since_version >= version_) return IndexBox{};
  for (std::size_t b = 0; b < block_stamp_.size(); ++b) {
    if (block_stamp_[b] <= since_version) continue;
    const IndexBox box = blockBox(b);
    region.min = region.min.cwiseMin(box.min);
    region.max = region.max.cwiseMax(box.max);
  }
  return region.empty() ? IndexBox{} : region;
}

void OccupancyMap::changeState(std::size_t linear, VoxelState s) {
  Voxel& vx = voxels_[linear];
  const bool was_known = vx.state != VoxelState::kUnknown;
  const bool is_known = s != VoxelState::kUnknown;
  if (vx.state == VoxelState::kFree) --num_free_;
  if (vx.state == VoxelState::kOccupied) --num_occupied_;
  if (s == VoxelState::kFree) ++num_free_;
  if (s == VoxelState::kOccupied) ++num_occupied_;
  if (was_known != is_known) {
    const std::size_t b = blockOf(indexOf(linear));
    block_known_[b] += is_known ? 1u : static_cast<std::uint32_t>(-1);
  }
  if (!(vx.flags & kPendingFlag)) {
    // Remember the committed state so commitUpdate() sees net changes only.
    vx.flags = static_cast<std::uint8_t>((vx.flags & ~kPendingStateMask) | kPendingFlag |
                                         (static_cast<std::uint8_t>(vx.state) << kPendingStateShift));
    changed_.push_back(linear);
  }
  vx.state = s;
}

bool OccupancyMap::computeFrontier(std::size_t i) const {
  if (voxels_[i].state != VoxelState::kUnknown) return false;
  const Index3 c = indexOf(i);
  const std::ptrdiff_t step[3] = {1, grid_.dims().x(), static_cast<std::ptrdiff_t>(grid_.dims().x()) * grid_.dims().y()};
  bool any_free = false;
  for (int a = 0; a < 3; ++a) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const int n = c[a] + sgn;
      if (n < 0 || n >= grid_.dims()[a]) continue;
      const VoxelState s = voxels_[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + sgn * step[a])].state;
      if (s == VoxelState::kFree) {
        any_free = true;
        if (!config_.frontier_requires_no_occupied_neighbour) return true;
      } else if (s == VoxelState::kOccupied && config_.frontier_requires_no_occupied_neighbour) {
        return false;
      }
    }
  }
  return any_free;
}

void OccupancyMap::setFrontierFlag(std::size_t i, bool frontier) {
  Voxel& vx = voxels_[i];
  const bool was = (vx.flags & kFrontierFlag) != 0;
  if (was == frontier) return;
  const std::size_t b = blockOf(indexOf(i));
  if (frontier) {
    vx.flags |= kFrontierFlag;
    ++num_frontiers_;
    ++block_frontiers_[b];
  } else {
    vx.flags &= static_cast<std::uint8_t>(~kFrontierFlag);
    --num_frontiers_;
    --block_frontiers_[b];
  }
}

std::size_t OccupancyMap::commitUpdate() {
  // Keep only the voxels whose state differs from the committed one.
  std::size_t n = 0;
  for (const std::size_t i : changed_) {
    Voxel& vx = voxels_[i];
    const auto before = static_cast<VoxelState>((vx.flags & kPendingStateMask) >> kPendingStateShift);
    vx.flags = static_cast<std::uint8_t>(vx.flags & ~(kPendingFlag | kPendingStateMask));
    if (before != vx.state) changed_[n++] = i;
  }
  changed_.resize(n);
  if (n == 0) return 0;
  ++version_;
  const std::ptrdiff_t step[3] = {1, grid_.dims().x(), static_cast<std::ptrdiff_t>(grid_.dims().x()) * grid_.dims().y()};
  for (const std::size_t i : changed_) {
    // Only the changed voxel and its 6-neighbours can change their frontier flag; of the
    // neighbours only the unknown ones can be frontiers (thesis Algorithm 1, line 13).
    setFrontierFlag(i, computeFrontier(i));
    const Index3 c = indexOf(i);
    block_stamp_[blockOf(c)] = version_;
    for (int a = 0; a < 3; ++a) {
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        const int nc = c[a] + sgn;
        if (nc < 0 || nc >= grid_.dims()[a]) continue;
        const std::size_t j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + sgn * step[a]);
        if (voxels_[j].state == VoxelState::kUnknown || (voxels_[j].flags & kFrontierFlag))
          setFrontierFlag(j, computeFrontier(j));
      }
    }
  }
  changed_.clear();
  return n;
}

void OccupancyMap::setState(const Index3& ijk, VoxelState s) {
  if (!contains(ijk))
    throw InvalidArgument("setState: voxel (" + std::to_string(ijk.x()) + ", " + std::to_string(ijk.y()) + ", " +
                          std::to_string(ijk.z()) + ") is outside the grid");
  const std::size_t i = linearIndex(ijk);
  Voxel& vx = voxels_[i];
  switch (s) {
    case VoxelState::kFree: vx.tsdf = 1.0f; vx.weight = static_cast<std::uint16_t>(weight_cap_); break;
    case VoxelState::kOccupied: vx.tsdf = 0.0f; vx.weight = static_cast<std::uint16_t>(weight_cap_); break;
    case VoxelState::kUnknown: vx.tsdf = 0.0f; vx.weight = 0; break;
  }
  if (vx.state != s) changeState(i, s);
}

void OccupancyMap::reset() {
  std::fill(voxels_.begin(), voxels_.end(), Voxel{});
  std::fill(block_frontiers_.begin(), block_frontiers_.end(), 0u);
  std::fill(block_known_.begin(), block_known_.end(), 0u);
  std::fill(block_stamp_.begin(), block_stamp_.end(), ++version_);
  changed_.clear();
  num_free_ = num_occupied_ = num_frontiers_ = 0;
}

void OccupancyMap::assignVoxels(std::vector<Voxel> voxels) {
  if (voxels.size() != voxels_.size())
    throw InvalidArgument("assignVoxels: got " + std::to_string(voxels.size()) + " voxels, the grid has " +
                          std::to_string(voxels_.size()));
  voxels_ = std::move(voxels);
  recountAll();
}

void OccupancyMap::recountAll() {
  std::fill(block_frontiers_.begin(), block_frontiers_.end(), 0u);
  std::fill(block_known_.begin(), block_known_.end(), 0u);
  num_free_ = num_occupied_ = num_frontiers_ = 0;
  changed_.clear();
  for (std::size_t i = 0; i < voxels_.size(); ++i) {
    Voxel& vx = voxels_[i];
    vx.state = vx.weight == 0 ? VoxelState::kUnknown : stateFromTsdf(vx.tsdf);
    vx.flags = 0;
    if (vx.state == VoxelState::kFree) ++num_free_;
    if (vx.state == VoxelState::kOccupied) ++num_occupied_;
    if (vx.state != VoxelState::kUnknown) ++block_known_[blockOf(indexOf(i))];
  }
  for (std::size_t i = 0; i < voxels_.size(); ++i)
    if (computeFrontier(i)) setFrontierFlag(i, true);
  std::fill(block_stamp_.begin(), block_stamp_.end(), ++version_);
}

}  // namespace voxplore
