// AEP, autonomous exploration planning (Selin, Tiger, Duberg, Heintz & Jensfelt, RA-L 2019,
// "Efficient Autonomous Exploration Planning of Large-Scale 3-D Environments"), as FLYBO runs it
// (thesis §3.3.6: only its trajectories made parametric): NBVP-style local planning on an
// OctoMap of its own (octomap_view.hpp) with a cache of the nodes whose gain it computed, a
// Gaussian-process estimate of new nodes' gains from the cache, and a global fallback to the
// cached nodes of high gain when the local gain is low. Registered as "aep". Defaults from the
// public code (aeplanner: param.cpp's defaults under rpl_exploration's exploration.yaml; the
// map of its octomap_server launch file; pigain's cache and GP); decisions.md, "AEP", says
// where ours differ.
//
// One iteration, from the vehicle's pose (the root):
// 1. The rest of the previous best branch is put back as a chain, each node's gain and yaw
//    computed again.
// 2. Nodes are added, initial_iterations of them, then on while the best score is below
//    gain_zero, at most cutoff_iterations: a sample uniform in the ball of
//    max_sampling_radius_m around the vehicle; its parent the cheapest node (path length)
//    within extension_range_m + 0.5 m (else the nearest), the sample shortened to
//    extension_range_m from it; it must lie in a known voxel of the box, and the segment keep
//    the robot radius from every voxel of positive log-odds (unknown space is not checked, as
//    in the original); RRT*-rewired within the same radius.
// 3. Gain (gainCubature): rays in azimuth steps of dtheta over the full circle and polar
//    steps of dphi over the vertical field of view, sampled every dr from r_min to r_max up to
//    the first voxel of positive log-odds; each unknown sample adds its spherical volume
//    element 2r²·dr·dθ·sin φ·sin(dφ/2), per azimuth bin; the yaw is the whole degree whose
//    horizontal field of view holds the most. A node near cached ones takes the GP's estimate
//    when its variance is below sigma_thresh (and the nearest cached node's yaw); otherwise
//    it is computed and, after the iteration, cached.
// 4. score(n) = score(parent) + gain(n)·exp(−λ·|n − parent|). A best score above gain_zero
//    flies the first edge of its branch (its optimal yaw), the branch kept for step 1.
//    Otherwise the global fallback: the cached nodes of gain above frontier_gain are the goals;
//    none left ends the exploration (AEP's only end); else the vehicle flies the cheapest path
//    over the cache graph to one.
// 5. Every reevaluation_period_s (of the frames' time), the cached nodes within 2·r_max of the
//    vehicle with gain above reevaluation_min_gain are computed again.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <random>
#include <unordered_map>
#include <vector>

#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/planning/octomap_view.hpp"

namespace voxplore {

struct AepPlannerConfig {
  OctomapViewConfig map;               ///< resolution 0.2 m, octomap_server's probabilities, log-odds > 0 occupied
  double dr_m = 0.1;                   ///< raycast/dr, (0, 5] m
  double dphi_deg = 10.0;              ///< raycast/dphi, (0, 90] deg
  double dtheta_deg = 10.0;            ///< raycast/dtheta, (0, 90] deg
  double r_min_m = 0.0;                ///< aep/gain/r_min, [0, r_max)
  double r_max_m = 5.0;                ///< aep/gain/r_max, (0, 50] m
  double gain_zero = 25.0;             ///< aep/gain/zero, m³
  double lambda = 0.75;                ///< aep/gain/lambda, [0, 100] 1/m
  double sigma_thresh = 0.2;           ///< aep/gain/sigma_thresh (on the GP's variance), [0, 10]
  double extension_range_m = 1.0;      ///< aep/tree/extension_range, (0, 50] m
  double max_sampling_radius_m = 10.0; ///< aep/tree/max_sampling_radius, (0, 1000] m
  std::size_t initial_iterations = 15; ///< aep/tree/initial_iterations, [1, 1e5]
  std::size_t cutoff_iterations = 30;  ///< aep/tree/cutoff_iterations, [1, 1e5]
  /// system/bbx/r; 0: the planning context's collision radius (with its margin). [0, 10] m
  double robot_radius_m = 0.0;
  double overshoot_m = 0.25;           ///< system/bbx/overshoot (the global paths' segments), [0, 10] m
  double frontier_gain = 16.0;         ///< the cached gain of a global goal (best_node_server's 16)
  double gp_box_m = 2.0;               ///< half-width of the GP's training box, (0, 50] m
  double gp_length_m = 1.0, gp_sigma_f = 1.0, gp_sigma_n = 0.1;  ///< squared-exponential kernel
  std::size_t gp_max_points = 200;     ///< the nearest cached nodes the GP trains on (ours), [1, 5000]
  double reevaluation_period_s = 5.0;  ///< (0, 600] s
  double reevaluation_min_gain = 2.0;
  std::size_t max_reevaluations = 200; ///< per period, nearest first (ours), [0, 1e5]
  std::size_t max_sample_tries = 1000; ///< samples for one node before the tree stops growing (ours), [1, 1e6]
  MinSnapOptions trajectory;
  AepPlannerConfig();
  void validate() const;
  /// Settings from key → value text (keys()); the map's with the prefix "octomap_". Throws
  /// InvalidArgument naming an unknown key or a bad value.
  static AepPlannerConfig fromParams(const PlannerParams& params);
  static const char* keys();
};

/// A node whose gain was computed (pigain's cache).
struct AepCachedNode {
  Vec3 p_W = Vec3::Zero();
  double gain = 0.0;
  double yaw_rad = 0.0;
};

/// The cache: cached nodes in a uniform grid of cells (the spatial index), their GP estimate.
class AepCache {
 public:
  explicit AepCache(double cell_m = 2.0);
  std::size_t size() const { return nodes_.size(); }
  const AepCachedNode& node(std::size_t i) const { return nodes_[i]; }
  AepCachedNode& mutableNode(std::size_t i) { return nodes_[i]; }
  std::size_t add(const AepCachedNode& n);
  /// Indices of the cached nodes within the axis-aligned box p ± half_m.
  std::vector<std::size_t> inBox(const Vec3& p_W, double half_m) const;
  struct Estimate {
    double mu = 0.0;
    double variance = 1.0;  ///< the GP's posterior variance (pigain's "sigma")
    double yaw_rad = 0.0;   ///< of the nearest training node
    std::size_t points = 0; ///< training nodes
  };
  /// GP regression (squared-exponential kernel, fixed hyperparameters) on the cached nodes in
  /// p ± box_m (the max_points nearest); no node: mu 0, variance 1.
  Estimate estimate(const Vec3& p_W, double box_m, double length_m, double sigma_f, double sigma_n,
                    std::size_t max_points) const;

 private:
  using Cell = std::uint64_t;
  Cell cellOf(const Vec3& p) const;
  double cell_m_;
  std::vector<AepCachedNode> nodes_;
  std::unordered_map<Cell, std::vector<std::size_t>> grid_;
};

class AepPlanner : public ExplorationPlanner {
 public:
  explicit AepPlanner(const AepPlannerConfig& config = {});
  std::string name() const override { return "aep"; }
  PlanResult plan(const PlanningContext& context) override;
  void observe(const DepthObservation& frame) override;
  bool observes() const override { return true; }
  std::vector<std::pair<std::string, double>> statistics() const override;

  const AepPlannerConfig& config() const { return config_; }
  OctomapView& map() { return map_; }
  const AepCache& cache() const { return cache_; }
  AepCache& mutableCache() { return cache_; }

  struct Gain {
    double gain = 0.0;
    double yaw_rad = 0.0;
  };
  /// gainCubature at p_W for `camera`'s fields of view, within the box [lo, hi].
  Gain cubatureGain(const Vec3& p_W, const CameraConfig& camera, const Vec3& box_min_W, const Vec3& box_max_W) const;

  struct Node {
    Vec3 p_W = Vec3::Zero();
    double yaw_rad = 0.0;
    int parent = -1;
    double cost_m = 0.0;  ///< path length from the root
    double gain = 0.0;
    bool explicit_gain = false;
  };
  const std::vector<Node>& tree() const { return tree_; }
  /// Score of tree node i (step 4).
  double score(int i) const;
  /// Whether the last iteration took the global fallback, and the goals it had.
  bool lastWasGlobal() const { return last_global_; }

 private:
  bool collisionLine(const Vec3& a, const Vec3& b, double r, bool from_vehicle) const;
  PlanResult globalFallback(const PlanningContext& ctx, double r, const Vec3& lo, const Vec3& hi);

  AepPlannerConfig config_;
  OctomapView map_;
  AepCache cache_;
  std::vector<Node> tree_;
  std::vector<Node> branch_;  ///< the last best branch, root first
  std::atomic<double> last_frame_s_{0.0};  ///< newest frame time (observe() may run beside plan())
  std::optional<double> last_reevaluation_s_;
  bool last_global_ = false;
  /// The flown track, a point every metre since the first iteration (the cache graph's
  /// second kind of node; at most kMaxTrackPoints, later flight is not added).
  std::vector<Vec3> track_W_;
  static constexpr std::size_t kMaxTrackPoints = 20000;
  /// Per cached node, the global searches that did not reach it while it was a goal; from
  /// kMaxUnreached on it is no goal (the original would search for it until the budget ends).
  std::vector<std::uint8_t> unreached_;
  static constexpr std::uint8_t kMaxUnreached = 3;
  std::size_t explicit_gains_ = 0, estimated_gains_ = 0, reevaluations_ = 0, global_plans_ = 0;
};

}  // namespace voxplore
