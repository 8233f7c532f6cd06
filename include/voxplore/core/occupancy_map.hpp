// Dense voxel occupancy map with a normalised TSDF, states and frontier flags
// (thesis §2.4, DESIGN §4.1). The map holds data and answers queries; DepthIntegrator writes
// it and DistanceField derives from it. It owns no thread and no clock.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "voxplore/core/grid_geometry.hpp"
#include "voxplore/core/map_config.hpp"

namespace voxplore {

enum class VoxelState : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

/// One voxel: 8 bytes, stored contiguously for the whole box.
struct Voxel {
  float tsdf = 0.0f;           ///< normalised signed distance D ∈ [-1, 1] (valid if weight > 0)
  std::uint16_t weight = 0;    ///< running-average weight, 0 = never measured
  VoxelState state = VoxelState::kUnknown;
  std::uint8_t flags = 0;      ///< kFrontierFlag | internal bits
};
static_assert(sizeof(Voxel) == 8, "Voxel must stay 8 bytes");

constexpr std::uint8_t kFrontierFlag = 1u << 0;
// The other bits of Voxel::flags are internal to the map and its integrators (src/core).

/// State of the voxel that has normalised TSDF `d` (thesis §2.4.1): occupied if |D| ≤ 1/3,
/// free if D > 1/3, unknown behind the surface (D < -1/3, the unobservable interior).
inline VoxelState stateFromTsdf(float d) {
  constexpr float kThird = 1.0f / 3.0f;
  if (d > kThird) return VoxelState::kFree;
  if (d >= -kThird) return VoxelState::kOccupied;
  return VoxelState::kUnknown;
}

class OccupancyMap {
 public:
  /// Edge of the cubic blocks the map keeps statistics for (frontier and known counts,
  /// last-change stamps), in voxels.
  static constexpr int kBlockEdge = 8;

  /// Validates `config` (throws InvalidArgument) and allocates every voxel as unknown.
  explicit OccupancyMap(const MapConfig& config);

  const MapConfig& config() const { return config_; }
  const GridGeometry& grid() const { return grid_; }
  double resolution() const { return grid_.resolution(); }
  const Index3& dims() const { return grid_.dims(); }
  std::size_t numVoxels() const { return voxels_.size(); }
  /// World position of the minimum corner of voxel (0, 0, 0).
  const Vec3& origin_W() const { return grid_.origin_W(); }
  /// Distance from p_W to the nearest face of the map box (negative outside it). The box
  /// bounds every flight, and a surface lying on a face (the floor of most scenes) may have
  /// no voxel layer in the map, so planners keep their clearance from the faces too.
  double boxClearance(const Vec3& p_W) const {
    return std::min((p_W - config_.box_min_W).minCoeff(), (config_.box_max_W - p_W).minCoeff());
  }

  bool contains(const Index3& ijk) const { return grid_.contains(ijk); }
  std::size_t linearIndex(const Index3& ijk) const { return grid_.linearIndex(ijk); }
  Index3 indexOf(std::size_t linear) const { return grid_.indexOf(linear); }
  /// Voxel containing p_W (may lie outside the grid: check with contains()).
  Index3 voxelAt(const Vec3& p_W) const { return grid_.voxelAt(p_W); }
  Vec3 voxelCenter_W(const Index3& ijk) const { return grid_.voxelCenter_W(ijk); }

  const Voxel& voxel(std::size_t linear) const { return voxels_[linear]; }
  const Voxel& voxel(const Index3& ijk) const { return voxels_[linearIndex(ijk)]; }
  VoxelState state(const Index3& ijk) const { return voxel(ijk).state; }
  /// State at a world point; outside the grid counts as unknown.
  VoxelState stateAt(const Vec3& p_W) const;
  bool isFrontier(const Index3& ijk) const { return (voxel(ijk).flags & kFrontierFlag) != 0; }
  const std::vector<Voxel>& voxels() const { return voxels_; }

  std::size_t numFree() const { return num_free_; }
  std::size_t numOccupied() const { return num_occupied_; }
  std::size_t numFrontiers() const { return num_frontiers_; }
  /// Thesis eq. 3.3–3.4: (#free + #occupied) · r³.
  double exploredVolume_m3() const;

  /// Linear indices of all frontier voxels, ascending (only blocks holding frontiers are scanned).
  std::vector<std::size_t> frontierIndices() const;

  // --- block statistics -------------------------------------------------------------------
  const Index3& blockDims() const { return block_dims_; }
  std::size_t numBlocks() const { return block_frontiers_.size(); }
  std::size_t blockOf(const Index3& ijk) const {
    return (static_cast<std::size_t>(ijk.z() / kBlockEdge) * block_dims_.y() + ijk.y() / kBlockEdge) *
               block_dims_.x() + ijk.x() / kBlockEdge;
  }
  /// Voxel box covered by block `b`, clipped to the grid.
  IndexBox blockBox(std::size_t b) const;
  std::uint32_t blockFrontierCount(std::size_t b) const { return block_frontiers_[b]; }
  /// Free + occupied voxels of block `b`.
  std::uint32_t blockKnownCount(std::size_t b) const { return block_known_[b]; }

  // --- change tracking ---------------------------------------------------------------------
  /// Incremented by every committed update that changed at least one state.
  std::uint64_t version() const { return version_; }
  /// Bounding box (whole blocks, clipped to the grid) of the voxels whose state changed in
  /// updates committed after `since_version`; empty if none.
  IndexBox changedRegionSince(std::uint64_t since_version) const;

  // --- writing -----------------------------------------------------------------------------
  /// Fuses one normalised signed-distance measurement `d` ∈ [-1, 1] with weight `w` into
  /// voxel `linear` (weighted running average, weight capped), updating its state. Frontier
  /// flags follow at commitUpdate(). Hot path of the integrators.
  void fuse(std::size_t linear, float d, std::uint16_t w) {
    Voxel& vx = voxels_[linear];
    const std::uint32_t W = vx.weight;
    const std::uint32_t Wn = W + w;
    // 1/Wn from a table for the common Wn <= cap + 1 (a multiply instead of a divide).
    const float inv_wn = Wn < inv_weight_.size() ? inv_weight_[Wn] : 1.0f / static_cast<float>(Wn);
    vx.tsdf = W == 0 ? d : (vx.tsdf * static_cast<float>(W) + d * static_cast<float>(w)) * inv_wn;
    vx.weight = static_cast<std::uint16_t>(Wn < weight_cap_ ? Wn : weight_cap_);
    const VoxelState s = stateFromTsdf(vx.tsdf);
    if (s != vx.state) changeState(linear, s);
  }

  /// Sets a voxel as if measured with D = d at full weight (hand-built maps, tests, priors).
  void setState(const Index3& ijk, VoxelState s);

  /// Recomputes the frontier flags around every voxel whose state differs from what it was
  /// at the previous commit (thesis Algorithm 1, lines 13–14) and stamps their blocks.
  /// Returns the number of such voxels (a voxel that changed and changed back counts 0).
  std::size_t commitUpdate();

  /// Number of voxels whose state changed at least once since the last commit.
  std::size_t pendingChanges() const { return changed_.size(); }

  /// Clears the map to all-unknown (keeps geometry).
  void reset();

  /// Replaces all voxels (used by the loader); recomputes states, counters and flags from
  /// the TSDF/weight data. Throws InvalidArgument if the size does not match.
  void assignVoxels(std::vector<Voxel> voxels);

 private:
  friend struct MapScratch;  // the integrators' per-update bits (src/core/voxel_flags.hpp)
  void changeState(std::size_t linear, VoxelState s);
  bool computeFrontier(std::size_t linear) const;
  void setFrontierFlag(std::size_t linear, bool frontier);
  void recountAll();

  MapConfig config_;
  GridGeometry grid_;
  Index3 block_dims_;
  std::uint32_t weight_cap_;
  std::vector<Voxel> voxels_;
  std::vector<float> inv_weight_;  // 1/n for n = 0 .. weight_cap + 1 (entry 0 unused)
  std::vector<std::uint32_t> block_frontiers_;
  std::vector<std::uint32_t> block_known_;
  std::vector<std::uint64_t> block_stamp_;
  std::vector<std::size_t> changed_;
  std::size_t num_free_ = 0;
  std::size_t num_occupied_ = 0;
  std::size_t num_frontiers_ = 0;
  std::uint64_t version_ = 0;
};

}  // namespace voxplore
