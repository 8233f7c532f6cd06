// The one list of the planners voxplore ships. Every caller (the simulator, the onboard
// binary, tests, benchmarks) registers from it; adding a planner is one file pair under
// planners/ and one line in builtin_planners.cpp.
#pragma once

#include <string>
#include <vector>

namespace voxplore {

/// Registers every built-in planner in PlannerRegistry::instance(). Idempotent and
/// thread-safe (the first call registers them all, later calls do nothing).
void registerBuiltinPlanners();

/// Names of the built-in planners, in the order of the list.
std::vector<std::string> builtinPlannerNames();

}  // namespace voxplore
