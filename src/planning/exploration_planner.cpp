#include "voxplore/planning/exploration_planner.hpp"

#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"

namespace voxplore {

void PlanningContext::validate() const {
  if (map == nullptr) throw InvalidArgument("planning context: map is missing");
  if (distance_field == nullptr || distance_field->empty())
    throw InvalidArgument("planning context: distance field is missing or not computed");
  if (distance_field->dims() != map->dims())
    throw InvalidArgument("planning context: the distance field was computed on another grid");
  if (!p_W.allFinite() || !std::isfinite(yaw_rad)) throw InvalidArgument("planning context: the pose is not finite");
  limits.validate();
  camera.validate();
  if (!(collision_radius_m > 0.0 && collision_radius_m < 10.0))
    throw InvalidArgument("planning context: collision_radius_m = " + std::to_string(collision_radius_m) +
                          " is out of range; allowed: (0, 10) m");
  if (!(vehicle_radius_m > 0.0 && vehicle_radius_m < 10.0))
    throw InvalidArgument("planning context: vehicle_radius_m = " + std::to_string(vehicle_radius_m) +
                          " is out of range; allowed: (0, 10) m");
  if (!(budget.time_s > 0.0 && budget.time_s <= 600.0))
    throw InvalidArgument("planning context: budget.time_s = " + std::to_string(budget.time_s) +
                          " is out of range; allowed: (0, 600] s");
  if (budget.max_iterations > 100000000)
    throw InvalidArgument("planning context: budget.max_iterations = " + std::to_string(budget.max_iterations) +
                          " is out of range; allowed: 0 (time only) or [1, 1e8]");
}

PlannerRegistry& PlannerRegistry::instance() {
  static PlannerRegistry registry;
  return registry;
}

void PlannerRegistry::add(const std::string& name, Factory factory) {
  if (name.empty()) throw InvalidArgument("planner registry: a planner needs a name");
  if (!factory) throw InvalidArgument("planner registry: planner '" + name + "' has no factory");
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!factories_.emplace(name, std::move(factory)).second)
    throw InvalidArgument("planner registry: a planner named '" + name + "' is already registered");
}

std::unique_ptr<ExplorationPlanner> PlannerRegistry::create(const std::string& name, const PlannerParams& params) const {
  Factory factory;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = factories_.find(name);
    if (it != factories_.end()) factory = it->second;
  }
  if (!factory) {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::ostringstream os;
    os << "unknown planner '" << name << "'; known planners:";
    if (factories_.empty()) os << " (none registered)";
    for (const auto& [n, f] : factories_) os << ' ' << n;
    throw InvalidArgument(os.str());
  }
  return factory(params);  // outside the lock: a factory may itself use the registry
}

bool PlannerRegistry::contains(const std::string& name) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return factories_.count(name) > 0;
}

std::vector<std::string> PlannerRegistry::names() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [n, f] : factories_) out.push_back(n);
  return out;
}

}  // namespace voxplore
