#include "sim/sitl/run_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "sim/world/scene.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore::sim {

std::int64_t stepsPerPeriod(const char* field, double period_s, double step_s) {
  const double n = period_s / step_s;
  const double rounded = std::round(n);
  if (rounded < 1.0 || std::abs(n - rounded) > 1e-6 * std::max(1.0, rounded)) {
    std::ostringstream os;
    os << "run config: " << field << " gives a period of " << period_s << " s, which is not a whole number of "
       << step_s << " s dynamics steps";
    throw InvalidArgument(os.str());
  }
  return static_cast<std::int64_t>(rounded);
}

void ExplorationRunConfig::validate() const {
  if (!(time_budget_s == 0.0 || (time_budget_s > 0.0 && time_budget_s <= 1e6)))
    throw InvalidArgument("run config: time_budget_s = " + std::to_string(time_budget_s) +
                          " is out of range; allowed: (0, 1e6] s, or 0 for the scene's budget");
  if (planner.empty()) throw InvalidArgument("run config: planner name is empty");
  if (controller.empty()) throw InvalidArgument("run config: controller name is empty");
  requireInRange("run_config", "modelled_planning_time_s", modelled_planning_time_s, 1e-3, 10.0);
  requireInRange("run_config", "deterministic_rrt_iterations", deterministic_rrt_iterations, 1, 1e6);
  requireInRange("run_config", "dynamics_rate_hz", dynamics_rate_hz, 500.0, 10000.0);
  requireInRange("run_config", "odometry_rate_hz", odometry_rate_hz, 1.0, dynamics_rate_hz);
  requireInRange("run_config", "rate_factor", rate_factor, 0.01, 100.0);
  requireInRange("run_config", "depth_rate_hz", depth_rate_hz, 0.1, 200.0);
  requireInRange("run_config", "edf_period_s", edf_period_s, 1e-3, 60.0);
  requireInRange("run_config", "volume_period_s", volume_period_s, 1e-3, 60.0);
  requireInRange("run_config", "planning_margin_voxels", planning_margin_voxels, 0.0, 5.0);
  requireInRange("run_config", "tracking_margin_m", tracking_margin_m, 0.0, 0.5);
  requireInRange("run_config", "edf_clip_m", edf_clip_m, 0.05, 10.0);
  requireInRange("run_config", "planner_time_budget_s", planner_time_budget_s, 1e-3, 60.0);
  requireInRange("run_config", "render_threads", render_threads, 1, 256);
  requireInRange("run_config", "max_failed_iterations", max_failed_iterations, 1, 1000);
  requireInRange("run_config", "reconstruction_rate_hz", reconstruction_rate_hz, 0.1, depth_rate_hz);
  requireInRange("run_config", "recall_period_s", recall_period_s, 0.1, 1e6);
  requireInRange("run_config", "mesh_cluster_m", mesh_cluster_m, 0.0, 1.0);
  reconstruction_tsdf.validate();
  for (int a = 0; a < 3; ++a)
    requireInRange("run_config", std::string("camera_mount_m[") + "xyz"[a] + "]", camera_mount_m[a], -1.0, 1.0, "m");
  requireInOpenRange("run_config", "camera_tilt_rad", camera_tilt_rad, -1.5, 1.5, "rad");
  if (std::isnan(ground_truth_min_z_m) || std::isnan(ground_truth_max_z_m) ||
      !(ground_truth_min_z_m < ground_truth_max_z_m))
    throw InvalidArgument("run config: ground_truth_min_z_m = " + std::to_string(ground_truth_min_z_m) +
                          " must be below ground_truth_max_z_m = " + std::to_string(ground_truth_max_z_m));
  if (reconstruction) {
    const double ratio = depth_rate_hz / reconstruction_rate_hz;
    if (std::abs(ratio - std::round(ratio)) > 1e-9)
      throw InvalidArgument("run config: reconstruction_rate_hz = " + std::to_string(reconstruction_rate_hz) +
                            " must divide depth_rate_hz = " + std::to_string(depth_rate_hz));
  }
  const double step = 1.0 / dynamics_rate_hz;
  stepsPerPeriod("odometry_rate_hz", 1.0 / odometry_rate_hz, step);
  stepsPerPeriod("depth_rate_hz", 1.0 / depth_rate_hz, step);
  stepsPerPeriod("edf_period_s", edf_period_s, step);
  stepsPerPeriod("volume_period_s", volume_period_s, step);
  stepsPerPeriod("recall_period_s", recall_period_s, step);
}

ExplorationRunConfig loadRunConfig(const std::string& yaml_path, const ExplorationRunConfig& base) {
  std::ifstream in(yaml_path);
  if (!in) throw FormatError(yaml_path + ": cannot open the run config file");
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(yaml_path, ec);
  if (!ec && size > kMaxSettingsFileBytes)
    throw FormatError(yaml_path + ": the run config file is " + std::to_string(size) + " bytes; run config files are at "
                      "most " + std::to_string(kMaxSettingsFileBytes) + " bytes");
  std::stringstream text;
  text << in.rdbuf();
  return parseRunConfigText(text.str(), yaml_path, base);
}

ExplorationRunConfig parseRunConfigText(const std::string& text, const std::string& yaml_path,
                                        const ExplorationRunConfig& base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FormatError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  ExplorationRunConfig c = base;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw FormatError(yaml_path + ": the run config must be a map of settings");
  auto where = [&](const YAML::Node& n) {
    return yaml_path + (n.Mark().is_null() ? std::string() : ":" + std::to_string(n.Mark().line + 1));
  };
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw FormatError(where(kv.first) + ": a setting's name must be a plain word");
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    auto as = [&](auto* out, const char* type) {
      using T = std::remove_pointer_t<decltype(out)>;
      try {
        if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "not a scalar");
        *out = v.as<T>();
      } catch (const YAML::Exception&) {
        throw FormatError(where(v) + ": " + key + " must be " + type);
      }
    };
    if (key == "seed") as(&c.seed, "an unsigned integer");
    else if (key == "time_budget_s") as(&c.time_budget_s, "a number (seconds)");
    else if (key == "planner") as(&c.planner, "a planner name");
    else if (key == "controller") as(&c.controller, "a controller name");
    else if (key == "deterministic") as(&c.deterministic, "true or false");
    else if (key == "modelled_planning_time_s") as(&c.modelled_planning_time_s, "a number (seconds)");
    else if (key == "deterministic_rrt_iterations") as(&c.deterministic_rrt_iterations, "an integer");
    else if (key == "dynamics_rate_hz") as(&c.dynamics_rate_hz, "a number (Hz)");
    else if (key == "odometry_rate_hz") as(&c.odometry_rate_hz, "a number (Hz)");
    else if (key == "depth_rate_hz") as(&c.depth_rate_hz, "a number (Hz)");
    else if (key == "edf_period_s") as(&c.edf_period_s, "a number (seconds)");
    else if (key == "volume_period_s") as(&c.volume_period_s, "a number (seconds)");
    else if (key == "depth_noise") as(&c.depth_noise, "true or false");
    else if (key == "odometry_noise") as(&c.odometry_noise, "true or false");
    else if (key == "control_on_odometry") as(&c.control_on_odometry, "true or false");
    else if (key == "planning_margin_voxels") as(&c.planning_margin_voxels, "a number (voxels)");
    else if (key == "tracking_margin_m") as(&c.tracking_margin_m, "a number (metres)");
    else if (key == "edf_clip_m") as(&c.edf_clip_m, "a number (metres)");
    else if (key == "planner_time_budget_s") as(&c.planner_time_budget_s, "a number (seconds)");
    else if (key == "render_threads") as(&c.render_threads, "an integer");
    else if (key == "max_failed_iterations") as(&c.max_failed_iterations, "an integer");
    else if (key == "reconstruction") as(&c.reconstruction, "true or false");
    else if (key == "reconstruction_rate_hz") as(&c.reconstruction_rate_hz, "a number (Hz)");
    else if (key == "recall_period_s") as(&c.recall_period_s, "a number (seconds)");
    else if (key == "reconstruction_voxel_m") as(&c.reconstruction_tsdf.voxel_m, "a number (metres)");
    else if (key == "reconstruction_truncation_m") as(&c.reconstruction_tsdf.truncation_m, "a number (metres)");
    else if (key == "ground_truth_min_z_m") as(&c.ground_truth_min_z_m, "a number (metres)");
    else if (key == "ground_truth_max_z_m") as(&c.ground_truth_max_z_m, "a number (metres)");
    else if (key == "camera_tilt_rad") as(&c.camera_tilt_rad, "a number (radians)");
    else if (key == "mesh") {
      std::string m;
      as(&m, "none or final");
      if (m != "none" && m != "final") throw FormatError(where(v) + ": mesh '" + m + "' is unknown; known: none, final");
      c.write_mesh = m == "final";
    }
    else if (key == "mesh_cluster_m") as(&c.mesh_cluster_m, "a number (metres)");
    else if (key == "mission") {
      std::string m;
      as(&m, "full or benchmark");
      if (m != "full" && m != "benchmark") throw FormatError(where(v) + ": mission '" + m + "' is unknown; known: full, benchmark");
      c.full_mission = m == "full";
    }
    else if (key == "camera_mount_m") {
      if (!v.IsSequence() || v.size() != 3) throw FormatError(where(v) + ": camera_mount_m must be [x, y, z] in metres");
      for (std::size_t a = 0; a < 3; ++a) {
        try {
          if (!v[a].IsScalar()) throw YAML::Exception(v[a].Mark(), "not a scalar");
          c.camera_mount_m[static_cast<int>(a)] = v[a].as<double>();
        } catch (const YAML::Exception&) {
          throw FormatError(where(v[a]) + ": camera_mount_m must be [x, y, z] in metres");
        }
      }
    } else if (key == "controller_params") {
      if (!v.IsMap()) throw FormatError(where(v) + ": controller_params must be a map of controller settings");
      for (const auto& p : v) {
        if (!p.first.IsScalar())
          throw FormatError(where(p.first) + ": a controller setting's name must be a plain word");
        if (!p.second.IsScalar())
          throw FormatError(where(p.second) + ": controller_params." + p.first.as<std::string>() + " must be a scalar");
        c.controller_params[p.first.as<std::string>()] = p.second.as<std::string>();
      }
    } else if (key == "planner_params") {
      if (!v.IsMap()) throw FormatError(where(v) + ": planner_params must be a map of planner settings");
      for (const auto& p : v) {
        if (!p.first.IsScalar())
          throw FormatError(where(p.first) + ": a planner setting's name must be a plain word");
        if (!p.second.IsScalar())
          throw FormatError(where(p.second) + ": planner_params." + p.first.as<std::string>() + " must be a scalar");
        c.planner_params[p.first.as<std::string>()] = p.second.as<std::string>();
      }
    } else {
      throw FormatError(where(kv.first) + ": unknown key '" + key +
                        "'; allowed: seed, time_budget_s, planner, planner_params, controller, controller_params, deterministic, "
                        "modelled_planning_time_s, deterministic_rrt_iterations, dynamics_rate_hz, odometry_rate_hz, "
                        "depth_rate_hz, edf_period_s, volume_period_s, depth_noise, odometry_noise, "
                        "control_on_odometry, planning_margin_voxels, tracking_margin_m, edf_clip_m, planner_time_budget_s, render_threads, "
                        "max_failed_iterations, reconstruction, reconstruction_rate_hz, recall_period_s, reconstruction_voxel_m, "
                        "reconstruction_truncation_m, ground_truth_min_z_m, ground_truth_max_z_m, camera_mount_m, camera_tilt_rad, mission, mesh, mesh_cluster_m");
    }
  }
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw FormatError(yaml_path + ": " + e.what());
  }
  return c;
}

}  // namespace voxplore::sim
