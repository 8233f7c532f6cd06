#include "voxplore/planning/planners/esm_recon_planner.hpp"

#include "voxplore/core/error.hpp"

namespace voxplore {

EsmReconPlannerConfig::EsmReconPlannerConfig() { esm.gain.kind = EsmGainKind::kReconstruction; }

EsmReconPlannerConfig EsmReconPlannerConfig::fromParams(const PlannerParams& params) {
  EsmReconPlannerConfig c;
  for (const auto& kv : params)
    if (!c.esm.parse("esm_recon planner", kv.first, kv.second))
      throw InvalidArgument("esm_recon planner: unknown setting '" + kv.first + "'; known: " + EsmPlannerConfig::keys());
  c.validate();
  return c;
}

void EsmReconPlannerConfig::validate() const { esm.validate(); }

EsmReconPlanner::EsmReconPlanner(const EsmReconPlannerConfig& config) : EsmPlanner("esm_recon", config.esm) {}

}  // namespace voxplore
