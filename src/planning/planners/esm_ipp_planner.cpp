#include "voxplore/planning/planners/esm_ipp_planner.hpp"

#include "voxplore/core/error.hpp"

namespace voxplore {

EsmIppPlannerConfig::EsmIppPlannerConfig() { esm.gain.kind = EsmGainKind::kVolumetric; }

EsmIppPlannerConfig EsmIppPlannerConfig::fromParams(const PlannerParams& params) {
  EsmIppPlannerConfig c;
  for (const auto& kv : params)
    if (!c.esm.parse("esm_ipp planner", kv.first, kv.second))
      throw InvalidArgument("esm_ipp planner: unknown setting '" + kv.first + "'; known: " + EsmPlannerConfig::keys());
  if (c.esm.gain.kind != EsmGainKind::kVolumetric) throw InvalidArgument("esm_ipp planner: its gain is the volumetric one");
  c.validate();
  return c;
}

void EsmIppPlannerConfig::validate() const { esm.validate(); }

EsmIppPlanner::EsmIppPlanner(const EsmIppPlannerConfig& config) : EsmPlanner("esm_ipp", config.esm) {}

}  // namespace voxplore
