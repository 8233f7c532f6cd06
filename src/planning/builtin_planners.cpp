#include "voxplore/planning/builtin_planners.hpp"

#include <memory>
#include <mutex>

#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/planning/planners/aep_planner.hpp"
#include "voxplore/planning/planners/classic_planner.hpp"
#include "voxplore/planning/planners/esm_ipp_planner.hpp"
#include "voxplore/planning/planners/esm_recon_planner.hpp"
#include "voxplore/planning/planners/nbvp_planner.hpp"
#include "voxplore/planning/planners/rapid_planner.hpp"
#include "voxplore/planning/planners/splat_planner.hpp"

namespace voxplore {

namespace {

struct BuiltinPlanner {
  const char* name;
  PlannerRegistry::Factory factory;
};

const std::vector<BuiltinPlanner>& builtins() {
  static const std::vector<BuiltinPlanner> list = {
      {"splat", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<SplatPlanner>(SplatPlannerConfig::fromParams(p));
       }},
      {"classic", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<ClassicPlanner>(ClassicPlannerConfig::fromParams(p));
       }},
      {"rapid", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<RapidPlanner>(RapidPlannerConfig::fromParams(p));
       }},
      {"esm_ipp", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<EsmIppPlanner>(EsmIppPlannerConfig::fromParams(p));
       }},
      {"esm_recon", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<EsmReconPlanner>(EsmReconPlannerConfig::fromParams(p));
       }},
      {"aep", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<AepPlanner>(AepPlannerConfig::fromParams(p));
       }},
      {"nbvp", [](const PlannerParams& p) -> std::unique_ptr<ExplorationPlanner> {
         return std::make_unique<NbvpPlanner>(NbvpPlannerConfig::fromParams(p));
       }},
  };
  return list;
}

}  // namespace

void registerBuiltinPlanners() {
  static std::once_flag once;
  std::call_once(once, [] {
    PlannerRegistry& registry = PlannerRegistry::instance();
    for (const BuiltinPlanner& b : builtins())
      if (!registry.contains(b.name)) registry.add(b.name, b.factory);
  });
}

std::vector<std::string> builtinPlannerNames() {
  std::vector<std::string> names;
  for (const BuiltinPlanner& b : builtins()) names.emplace_back(b.name);
  return names;
}

}  // namespace voxplore
