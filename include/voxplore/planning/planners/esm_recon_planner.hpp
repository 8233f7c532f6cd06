// ESM_Recon (Schmid et al., RA-L 2020), as FLYBO runs it (thesis §3.3.5): the online RRT*
// tree of esm_tree.hpp with the reconstruction gain (esm_gain.hpp): observed surfaces count by
// the impact one more observation would have on their TSDF weight, the unknown voxels next to
// them as frontiers, other unknown space only by new_voxel_weight (0 by default, as in the
// public code's reconstruction planner config, whose VoxelWeightEvaluator defaults these
// are). Registered as "esm_recon".
#pragma once

#include "voxplore/planning/esm_tree.hpp"

namespace voxplore {

struct EsmReconPlannerConfig {
  EsmPlannerConfig esm;
  EsmReconPlannerConfig();
  /// Settings from key → value text (EsmPlannerConfig::keys()). Throws InvalidArgument naming
  /// an unknown key or a bad value.
  static EsmReconPlannerConfig fromParams(const PlannerParams& params);
  void validate() const;
};

class EsmReconPlanner : public EsmPlanner {
 public:
  explicit EsmReconPlanner(const EsmReconPlannerConfig& config = {});
};

}  // namespace voxplore
