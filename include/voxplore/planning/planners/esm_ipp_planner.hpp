// ESM_IPP (Schmid et al., RA-L 2020, "An efficient sampling-based method for online
// informative path planning in unknown environments"), as FLYBO runs it (thesis §3.3.5): the
// online RRT* tree of esm_tree.hpp with the volumetric gain (the unknown voxels a view's rays
// pass, esm_gain.hpp). Registered as "esm_ipp". Its defaults are the public code's
// (mav_active_3d_planning, the RRTStar generator of its reconstruction planner config, the
// NaiveEvaluator of its exploration planner config); decisions.md, "ESM", says where ours
// differ.
#pragma once

#include "voxplore/planning/esm_tree.hpp"

namespace voxplore {

struct EsmIppPlannerConfig {
  EsmPlannerConfig esm;
  EsmIppPlannerConfig();
  /// Settings from key → value text (EsmPlannerConfig::keys()). Throws InvalidArgument naming
  /// an unknown key or a bad value.
  static EsmIppPlannerConfig fromParams(const PlannerParams& params);
  void validate() const;
};

class EsmIppPlanner : public EsmPlanner {
 public:
  explicit EsmIppPlanner(const EsmIppPlannerConfig& config = {});
};

}  // namespace voxplore
