// NBVP, the receding-horizon next-best-view planner (Bircher et al., ICRA 2016, "Receding
// Horizon Next-Best-View Planner for 3D Exploration"), as FLYBO runs it (thesis §3.3.4): on an
// OctoMap of its own (octomap_view.hpp) whose update runs beside the planner. Registered as
// "nbvp". Its defaults are the public code's (nbvplanner: the RRT of rrt.cpp, the parameters
// of its exploration.yaml over setParams()'s defaults; the map of volumetric_mapping's
// defaults at the launch files' resolution); decisions.md, "NBVP", says where ours differ.
//
// One iteration, from the vehicle's pose (the root, gain 0):
// 1. The rest of the previous best branch is put back, leaf first: each node joined to its
//    nearest node, shortened to extension_range_m, kept if its edge is free, its gain computed
//    again.
// 2. Samples are drawn uniformly in the ball around the root whose radius is the map box's
//    diagonal, inside the box by half the robot box; each joins its nearest node, shortened to
//    extension_range_m, and is kept if the robot box swept along the edge, overshoot_m past
//    its end, meets only free voxels (unknown space is not flown into). Its yaw is uniform.
// 3. A node's gain (eq. 3 of the paper): parent's gain + g(node)·exp(−λ·d), d the path length
//    from the root; g counts, on the voxel grid within gain_range_m, the voxels inside the
//    camera's four side planes by at least √2 voxels (no near or far plane) and not hidden by
//    an occupied voxel: unknown ones weigh gain_unmapped, occupied gain_occupied, free
//    gain_free, times the voxel volume.
// 4. Sampling goes on until a node has gain above gain_zero and initial_iterations nodes were
//    added. More than cutoff_iterations nodes without such gain end the exploration (the
//    original "No gain found, shutting down": its premature termination, kept). More than
//    1000·(nodes + 1) samples fly back to the previous root.
// 5. Only the first edge of the best branch is flown (rest to rest, the shared path →
//    trajectory step); the rest of the branch is kept for step 1.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/planning/octomap_view.hpp"

namespace voxplore {

struct NbvpPlannerConfig {
  OctomapViewConfig map;              ///< resolution 0.4 m, volumetric_mapping's probabilities
  double gain_free = 0.0;             ///< nbvp/gain/free
  double gain_occupied = 0.0;         ///< nbvp/gain/occupied
  double gain_unmapped = 1.0;         ///< nbvp/gain/unmapped
  double gain_range_m = 1.5;          ///< nbvp/gain/range, (0, 50] m
  double gain_zero = 0.0;             ///< nbvp/gain/zero
  double degressive_coeff = 0.5;      ///< λ, nbvp/gain/degressive_coeff, [0, 100] 1/m
  double extension_range_m = 1.0;     ///< nbvp/tree/extension_range, (0, 50] m
  std::size_t initial_iterations = 15;   ///< nbvp/tree/initial_iterations, [1, 1e6]
  std::size_t cutoff_iterations = 200;   ///< nbvp/tree/cuttoff_iterations, [1, 1e6]
  double overshoot_m = 0.5;           ///< system/bbx/overshoot, [0, 10] m
  /// The robot box (system/bbx/x, y, z); 0: the vehicle's own diameter along each axis
  /// (twice the planning context's vehicle_radius_m, without the planning margin: 0.6 m for
  /// FLYBO's vehicle, where the authors' MAV has 0.5 × 0.5 × 0.3 m). Each [0, 10] m.
  Vec3 robot_box_m = Vec3::Zero();
  MinSnapOptions trajectory;
  NbvpPlannerConfig();
  void validate() const;
  /// Settings from key → value text (keys()); the map's with the prefix "octomap_". Throws
  /// InvalidArgument naming an unknown key or a bad value.
  static NbvpPlannerConfig fromParams(const PlannerParams& params);
  static const char* keys();
};

class NbvpPlanner : public ExplorationPlanner {
 public:
  explicit NbvpPlanner(const NbvpPlannerConfig& config = {});
  std::string name() const override { return "nbvp"; }
  PlanResult plan(const PlanningContext& context) override;
  void observe(const DepthObservation& frame) override;
  bool observes() const override { return true; }
  std::vector<std::pair<std::string, double>> statistics() const override;

  const NbvpPlannerConfig& config() const { return config_; }
  OctomapView& map() { return map_; }

  struct Node {
    Vec3 p_W = Vec3::Zero();
    double yaw_rad = 0.0;
    int parent = -1;
    double distance_m = 0.0;  ///< path length from the root
    double gain = 0.0;        ///< accumulated along the branch (eq. 3)
  };
  /// The tree of the last iteration (root first) and its best node (-1: none).
  const std::vector<Node>& tree() const { return tree_; }
  int bestNode() const { return best_; }
  /// The rest of the last best branch (its first edge flown), leaf first: put back next time.
  const std::vector<Node>& branchMemory() const { return branch_memory_; }
  /// The g of a node at p_W facing yaw_rad (step 3) for `camera`, the grid clipped to the box
  /// [box_min_W, box_max_W).
  double viewGain(const Vec3& p_W, double yaw_rad, const CameraConfig& camera, const Vec3& box_min_W,
                  const Vec3& box_max_W);

 private:
  int addNode(const Vec3& target_W, double yaw_rad, const Vec3& box_m, const Vec3& lo, const Vec3& hi);
  void setCamera(const CameraConfig& camera);

  NbvpPlannerConfig config_;
  OctomapView map_;
  std::vector<Node> tree_;
  int best_ = -1;
  double best_gain_ = 0.0;
  std::vector<Node> branch_memory_;  ///< the rest of the last best branch, leaf first
  std::vector<Vec3> history_;        ///< roots of the edges flown, newest last
  std::optional<CameraConfig> camera_;
  std::vector<Vec3> normals_B_;      ///< the camera's inward side-plane normals in the body frame
};

}  // namespace voxplore
