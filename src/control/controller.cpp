#include "voxplore/control/controller.hpp"

#include <sstream>

#include "voxplore/control/geometric_controller.hpp"
#include "voxplore/control/nmpc_controller.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore {

MultirotorSetpoint GeometricController::update(const FlatReference& reference, const MultirotorState& state,
                                               TimeNs /*t*/) {
  const ControlOutput out = compute(reference, state);
  MultirotorSetpoint s;
  s.kind = MultirotorSetpoint::Kind::kRotorSpeeds;
  switch (out.status) {
    case ControlOutput::Status::kOk: s.status = MultirotorSetpoint::Status::kOk; break;
    case ControlOutput::Status::kInvalidState: s.status = MultirotorSetpoint::Status::kInvalidState; break;
    case ControlOutput::Status::kInvalidReference: s.status = MultirotorSetpoint::Status::kInvalidReference; break;
  }
  s.rotor_speeds_radps = out.rotor_speeds_radps;
  s.R_WB_des = out.R_WB_des;
  s.omega_B_des = out.omega_B_des;
  s.thrust_N = out.thrust_N;
  return s;
}

std::vector<std::string> builtinControllerNames() { return {"geometric", "nmpc"}; }

std::unique_ptr<MultirotorController> createController(const std::string& name, const QuadrotorParams& params,
                                                       const std::map<std::string, std::string>& settings) {
  if (name == "geometric") {
    if (!settings.empty())
      throw InvalidArgument("controller 'geometric' takes no controller_params (got '" + settings.begin()->first + "')");
    return std::make_unique<GeometricController>(params);
  }
  if (name == "nmpc") return std::make_unique<NmpcController>(params, NmpcControllerConfig::fromParams(params, settings));
  std::ostringstream os;
  os << "unknown controller '" << name << "'; known controllers:";
  for (const std::string& n : builtinControllerNames()) os << ' ' << n;
  throw InvalidArgument(os.str());
}

}  // namespace voxplore
