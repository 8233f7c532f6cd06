// The ESM tree (Schmid et al., RA-L 2020; public code mav_active_3d_planning, its RRTStar
// trajectory generator and GlobalNormalizedGain / SubsequentBest modules): one tree of
// straight segments kept from iteration to iteration and grown online from the committed
// segment's end, and the planner loop ESM_IPP and ESM_Recon share (EsmPlanner).
//
// Growing (the original's "semilocal" sampling): when the root changes and fewer than
// semilocal_count nodes lie within semilocal_radius_m of it, the next semilocal_count samples
// are drawn on that sphere around it; the others uniformly in the root ± the map box's
// diagonal. The sample is joined to its nearest node,
// shortened to max_extension_range_m, cut crop_margin_m before the first point that is not
// traversable, and dropped if the rest is at most crop_min_length_m or lies within
// max_density_range_m of a node. Its parent is then the neighbour (n_neighbors nearest within
// max_rewire_range_m, clear straight segment) with the least cost from the root (RRT*), and
// each neighbour whose cost through the new node is less is re-parented to it: a node's
// cost never increases. Cost: segment time, length / v_max.
//
// Value (GlobalNormalizedGain): a node's value is the best, over its subtree, of the gain
// summed along the path from the root over that path's cost; the root counts no gain. The
// next segment is the root's child of best value (SubsequentBest; ties broken by the seed).
// Committing it makes it the root and keeps exactly its subtree.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "voxplore/planning/esm_gain.hpp"
#include "voxplore/planning/exploration_planner.hpp"

namespace voxplore {

struct EsmTreeConfig {
  double max_extension_range_m = 1.5;  ///< (0, 50] m
  double min_path_length_m = 0.5;      ///< [0, 50] m
  double crop_margin_m = 0.3;          ///< [0, 10] m
  double crop_min_length_m = 0.5;      ///< [0, 50] m
  double max_density_range_m = 1.0;    ///< [0, 50] m
  std::size_t n_neighbors = 20;        ///< [1, 1000]
  double max_rewire_range_m = 1.6;     ///< [0, 50] m
  std::size_t semilocal_count = 10;    ///< [0, 1000]
  double semilocal_radius_m = 1.5;     ///< (0, 50] m
  double check_step_m = 0.05;          ///< segments checked this often, (0, 1] m
  /// On a commit, the old root's other children move (with their subtrees) under the node of
  /// the committed subtree that gives them the least cost (n_neighbors nearest within
  /// max_rewire_range_m, clear segment), as often as one more can; those that cannot hang
  /// under a copy of the old root put back as a child of the new one (the original's
  /// rewire_root and reinsert_root). Off: the committed subtree alone is kept.
  bool rewire_root = true;
  void validate() const;
};

struct EsmNode {
  Vec3 p_W = Vec3::Zero();
  double yaw_rad = 0.0;
  int parent = -1;
  std::vector<int> children;
  double gain = 0.0;             ///< the node's view (EsmView::gain)
  double segment_cost_s = 0.0;   ///< from the parent
  double cost_s = 0.0;           ///< from the root
  double gain_sum = 0.0;         ///< along the path from the root, the root excluded
  double value = 0.0;            ///< best gain_sum / cost_s over the subtree
  std::uint64_t evaluated_version = 0;  ///< map version the gain was computed at
};

class EsmTree {
 public:
  /// Whether the vehicle may be at p_W (known free, clear of obstacles, unknown space and
  /// the map box).
  using Traversable = std::function<bool(const Vec3&)>;
  /// Fills the node's gain and yaw (and evaluated_version).
  using Evaluate = std::function<void(EsmNode&)>;

  explicit EsmTree(const EsmTreeConfig& config = {});
  const EsmTreeConfig& config() const { return config_; }

  /// A tree of its root alone.
  void reset(const Vec3& root_W, double yaw_rad);
  bool empty() const { return nodes_.empty(); }
  std::size_t size() const { return nodes_.size(); }
  const EsmNode& node(int i) const { return nodes_.at(static_cast<std::size_t>(i)); }
  EsmNode& mutableNode(int i) { return nodes_.at(static_cast<std::size_t>(i)); }
  const EsmNode& root() const { return nodes_.front(); }

  /// One sample: the index of the node it added, or -1 (rejected). box_min/box_max bound
  /// the uniform samples' spread (the map box).
  int expand(std::mt19937_64& rng, const Vec3& box_min_W, const Vec3& box_max_W, double v_max, const Traversable& ok,
             const Evaluate& evaluate);

  /// Drops every segment no longer traversable, with its subtree. Returns the nodes dropped.
  std::size_t recheck(const Traversable& ok);
  /// Values of every node (GlobalNormalizedGain) from the current gains and costs.
  void computeValues();
  /// The root's child of best value (computeValues first); -1 if the root has none.
  int selectNext(std::mt19937_64& rng) const;
  /// The child becomes the root (index 0) and its subtree is kept: with rewire_root, after
  /// the rest of the tree has been moved into it (`ok` checks the new segments).
  void commit(int child, const Traversable& ok, double v_max);
  /// Drops node i and its subtree (not the root).
  void remove(int i);
  /// Costs and gain sums below node i from i's (after gains changed: updateSubtree(0)).
  void updateSubtree(int i);
  /// Whether the straight segment a→b is traversable (the first check step excepted when
  /// `skip_start`: a root the vehicle is already too close to an obstacle at).
  bool segmentClear(const Vec3& a, const Vec3& b, const Traversable& ok, bool skip_start = false) const;

 private:
  void attach(int child, int parent, double segment_cost_s);
  bool isAncestor(int a, int of) const;
  void compact(const std::vector<char>& keep, int new_root);

  EsmTreeConfig config_;
  std::vector<EsmNode> nodes_;
  bool check_local_ = true;     ///< the root changed: decide on semilocal samples
  std::size_t local_left_ = 0;  ///< semilocal samples still to draw
};

/// Settings of both ESM planners: the tree, the gain, and the loop's own.
struct EsmPlannerConfig {
  EsmTreeConfig tree;
  EsmGainConfig gain;
  /// Nodes added per iteration (each after up to maximum_tries samples): the original expands
  /// one sample at a time while the vehicle flies its segment; here each call of the planner,
  /// idle or in flight, adds a batch. [1, 10000].
  std::size_t expand_batch = 10;
  std::size_t maximum_tries = 1000;     ///< samples for one node, [1, 1e6]
  /// While a segment is flown the planner is called this often to grow the tree, (0, 10] s.
  double grow_period_s = 0.2;
  /// Gains of nodes within this of the vehicle are computed again when the map changed near
  /// them since (the original's update_range); 0: everywhere. [0, 100] m.
  double update_range_m = 3.0;
  std::size_t max_reevaluations = 100;  ///< per iteration, nearest first, [0, 1e6]
  /// Exploration is complete when, this many idle iterations in a row, no node of the tree
  /// has gain after it grew (the original never ends: FLYBO ran it to the time budget).
  /// [1, 1e6]
  std::size_t termination_iterations = 10;
  /// The back tracker (RotateReverse): a root without children flies the last segments back,
  /// turned by π (at most stack_size of them), else turns on the spot by this much.
  std::size_t stack_size = 10;          ///< [0, 1000]
  double rotate_rad = 3.2;              ///< (0, 2π]
  /// Within this of the vehicle unknown space is traversable (only occupied voxels must keep
  /// the collision radius): the original's clearing_radius of its exploration config. [0, 10] m
  double clearing_radius_m = 1.0;
  MinSnapOptions trajectory;
  void validate() const;
  /// Parses one setting into this config (tree, gain and loop keys); false if the key is not
  /// one of them. Throws InvalidArgument for a bad value.
  bool parse(const std::string& who, const std::string& key, const std::string& value);
  static const char* keys();  ///< the keys parse() knows, for error messages
};

/// The loop: grow, re-evaluate, select, commit, fly the segment rest to rest; while flying,
/// grow (answers kContinue).
class EsmPlanner : public ExplorationPlanner {
 public:
  EsmPlanner(std::string name, const EsmPlannerConfig& config);
  std::string name() const override { return name_; }
  PlanResult plan(const PlanningContext& context) override;
  const EsmTree& tree() const { return tree_; }
  const EsmPlannerConfig& config() const { return config_; }

 private:
  /// Grows the tree and re-evaluates stale gains within the iteration's budget; returns the
  /// nodes added.
  std::size_t grow(const PlanningContext& ctx, std::mt19937_64& rng);
  PlanResult backtrack(const PlanningContext& ctx, const Vec3& p0, double yaw0);

  std::string name_;
  EsmPlannerConfig config_;
  EsmTree tree_;
  EsmGain gain_;
  std::size_t quiet_iterations_ = 0; ///< idle iterations in a row with no node of gain
  std::vector<Vec3> stack_;          ///< segment starts flown, newest last (the back tracker's)
};

}  // namespace voxplore
