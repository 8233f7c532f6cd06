#include "sim/eval/run_outputs.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/map_io.hpp"
#include "voxplore/core/memory_budget.hpp"
#include "voxplore/recon/mesh_ply.hpp"

namespace voxplore::sim {

namespace {

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

}  // namespace

std::string summaryJson(const ExplorationRunResult& r) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"scene\": " << jsonString(r.scene) << ",\n";
  o << "  \"planner\": " << jsonString(r.planner) << ",\n";
  o << "  \"seed\": " << r.seed << ",\n";
  o << "  \"deterministic\": " << (r.deterministic ? "true" : "false") << ",\n";
  o << "  \"time_budget_s\": " << num(r.time_budget_s) << ",\n";
  o << "  \"sim_duration_s\": " << num(r.sim_duration_s) << ",\n";
  o << "  \"end_reason\": " << jsonString(r.end_reason) << ",\n";
  o << "  \"explored_m3\": " << num(r.explored_m3) << ",\n";
  o << "  \"observable_m3\": " << num(r.observable_m3) << ",\n";
  o << "  \"observed_m3\": " << num(r.observed_m3) << ",\n";
  o << "  \"coverage\": " << num(r.coverage) << ",\n";
  const auto reached = [](double t) { return t >= 0.0 ? num(t) : std::string("null"); };
  o << "  \"time_to_90_s\": " << reached(r.t90_s) << ",\n";
  o << "  \"time_to_95_s\": " << reached(r.t95_s) << ",\n";
  o << "  \"time_to_99_s\": " << reached(r.t99_s) << ",\n";
  o << "  \"distance_flown_m\": " << num(r.distance_flown_m) << ",\n";
  o << "  \"planner_iterations\": " << r.iterations << ",\n";
  o << "  \"frontiers_at_end\": " << r.frontiers_at_end << ",\n";
  o << "  \"reachable_frontiers_at_end\": " << r.reachable_frontiers_at_end << ",\n";
  o << "  \"depth_frames\": " << r.depth_frames << ",\n";
  o << "  \"depth_pixels_out_of_range\": " << r.depth_pixels_out_of_range << ",\n";
  o << "  \"controller_fallbacks\": " << r.controller_fallbacks << ",\n";
  o << "  \"controller_holds\": " << r.controller_holds << ",\n";
  if (r.requests_in_flight > 0) {
    o << "  \"requests_in_flight\": " << r.requests_in_flight << ",\n";
    o << "  \"handovers\": " << r.handovers << ",\n";
    o << "  \"late_plans\": " << r.late_plans << ",\n";
    o << "  \"refused_handovers\": " << r.refused_handovers << ",\n";
  }
  if (!r.planner_stats.empty()) {
    o << "  \"planner_stats\": {";
    for (std::size_t i = 0; i < r.planner_stats.size(); ++i)
      o << (i ? ", \"" : "\"") << r.planner_stats[i].first << "\": " << num(r.planner_stats[i].second);
    o << "},\n";
  }
  o << "  \"collisions\": " << r.collisions;
  if (r.collisions > 0) {
    o << ",\n  \"first_collision\": {\"t_s\": " << num(r.collision_t_s) << ", \"p_W\": [" << num(r.collision_p_W.x())
      << ", " << num(r.collision_p_W.y()) << ", " << num(r.collision_p_W.z()) << "]}";
  }
  if (r.scored) {
    const ReconstructionScore& q = r.reconstruction;
    o << ",\n  \"reconstruction\": {\"precision\": " << num(q.precision) << ", \"recall\": " << num(q.recall)
      << ", \"fscore\": " << num(q.fscore) << ", \"rmse_m\": " << num(q.rmse_m)
      << ", \"reconstructed_points\": " << q.reconstructed_points << ", \"ground_truth_points\": " << q.ground_truth_points
      << ", \"ground_truth_last_batch_new_fraction\": " << num(r.ground_truth_saturation) << "}";
    double t90 = r.sim_duration_s;  // time to 90 % recall
    bool reached = false;
    for (const RecallSample& s : r.recall)
      if (s.recall >= 0.9) {
        t90 = s.t_s;
        reached = true;
        break;
      }
    o << ",\n  \"time_to_90_recall_s\": " << (reached ? num(t90) : std::string("null"));
  }
  if (!r.deterministic) {
    o << ",\n  \"planning_compute_s\": " << num(r.planning_compute_s);
    o << ",\n  \"wall_time_s\": " << num(r.wall_time_s);
    o << ",\n  \"real_time_factor\": " << num(r.real_time_factor);
  }
  o << "\n}\n";
  return o.str();
}

std::vector<std::pair<const char*, double>> ExplorationRunResult::StageTimes::named() const {
  return {{"render", render},
          {"noise", noise},
          {"map_integration", map_integration},
          {"planner_map", planner_map},
          {"distance_field", distance_field},
          {"planning", planning},
          {"mission", mission},
          {"control", control},
          {"dynamics", dynamics},
          {"reconstruction", reconstruction},
          {"recall_scoring", recall_scoring},
          {"volume_scoring", volume_scoring},
          {"final_scoring", final_scoring},
          {"link", link},
          {"other", other}};
}

void writeRunOutputs(const ExplorationRunResult& r, const OccupancyMap& map, const std::string& out_dir,
                     const ReconstructionTsdf* reconstruction, double mesh_cluster_m) {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw Error("cannot create output folder " + out_dir + ": " + ec.message());
  const auto output0 = std::chrono::steady_clock::now();

  {
    const fs::path p = dir / "volume.csv";
    writeFileAtomically(p.string(), [&](std::ostream& f) {
    f << "t_s,explored_m3,observed_m3,distance_flown_m\n";
    char line[128];
    for (const VolumeSample& v : r.volume) {
      std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f,%.4f\n", v.t_s, v.explored_m3, v.observed_m3, v.distance_flown_m);
      f << line;
    }
    });
  }
  {
    const fs::path p = dir / "iterations.csv";
    writeFileAtomically(p.string(), [&](std::ostream& f) {
    f << "t_s,compute_ms,charged_s,goals,status,gain_m3,gain_per_s,trajectory_s,frontiers,reachable_frontiers,reason\n";
    char line[256];
    for (const IterationRecord& it : r.iteration_log) {
      // Compute time is wall clock: left out of deterministic runs' replayable files.
      std::snprintf(line, sizeof line, "%.3f,%.3f,%.3f,%zu,%s,%.6f,%.6f,%.3f,%lld,%lld,", it.t_s,
                    r.deterministic ? 0.0 : it.compute_ms, it.charged_s, it.goals, it.status.c_str(), it.gain_m3,
                    it.gain_per_s, it.trajectory_s, it.frontiers, it.reachable_frontiers);
      std::string reason = it.reason;  // CSV-quoted
      for (std::size_t i = 0; (i = reason.find('"', i)) != std::string::npos; i += 2) reason.insert(i, 1, '"');
      f << line << '"' << reason << "\"\n";
    }
    });
  }
  {
    const fs::path p = dir / "trajectory.csv";
    writeFileAtomically(p.string(), [&](std::ostream& f) {
    f << "t_s,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps\n";
    char line[256];
    for (const PoseSample& s : r.poses) {
      std::snprintf(line, sizeof line, "%.3f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f\n", s.t_s, s.p_W.x(),
                    s.p_W.y(), s.p_W.z(), s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z(), s.v_W.x(), s.v_W.y(),
                    s.v_W.z());
      f << line;
    }
    });
  }
  {
    const fs::path p = dir / "summary.json";
    writeFileAtomically(p.string(), [&](std::ostream& f) {
    f << summaryJson(r);
    });
  }
  {
    const fs::path p = dir / "recall.csv";
    writeFileAtomically(p.string(), [&](std::ostream& f) {
    f << "t_s,recall,reconstructed_points\n";
    char line[96];
    for (const RecallSample& s : r.recall) {
      std::snprintf(line, sizeof line, "%.3f,%.6f,%zu\n", s.t_s, s.recall, s.reconstructed_points);
      f << line;
    }
    });
  }
  if (reconstruction) {
    const TriangleMesh full = reconstruction->extractMesh();
    writeMeshPly(mesh_cluster_m > 0.0 ? clusterVertices(full, mesh_cluster_m) : full,
                 (dir / "reconstruction.ply").string());
  }
  // Each file is written to "<name>.tmp" and renamed over <name> once complete: a run that
  // fails (disk full, killed) leaves the previous file or none, never half of one.
  saveMap(map, (dir / "map.vxm").string());
  writeVoxelsPly(map, VoxelSelection::kOccupied, (dir / "occupied.ply").string());
  const double output_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - output0).count();

  // Last, with what the others took: wall time per stage, peak memory and the files' sizes.
  std::vector<std::pair<std::string, std::uint64_t>> sizes;
  std::uint64_t total = 0;
  for (const char* name : {"volume.csv", "iterations.csv", "trajectory.csv", "recall.csv", "summary.json",
                           "reconstruction.ply", "map.vxm", "occupied.ply"}) {
    const std::uintmax_t n = fs::file_size(dir / name, ec);
    if (ec) continue;  // not written by this run (recall.csv, reconstruction.ply)
    sizes.emplace_back(name, static_cast<std::uint64_t>(n));
    total += static_cast<std::uint64_t>(n);
  }
  const fs::path p = dir / "timing.json";
  writeFileAtomically(p.string(), [&](std::ostream& f) {
    f << "{\n  \"wall_time_s\": " << num(r.wall_time_s) << ",\n  \"real_time_factor\": " << num(r.real_time_factor)
      << ",\n  \"planning_compute_s\": " << num(r.planning_compute_s);
    f << ",\n  \"preparation_s\": " << num(r.preparation_s);
    f << ",\n  \"stages_s\": {";
    const auto stages = r.stages.named();
    for (std::size_t i = 0; i < stages.size(); ++i)
      f << (i ? ", " : "") << '"' << stages[i].first << "\": " << num(stages[i].second);
    f << "},\n  \"output_s\": " << num(output_s);
    f << ",\n  \"peak_resident_bytes\": " << peakResidentBytes();
    f << ",\n  \"output_bytes\": " << total << ",\n  \"files_bytes\": {";
    for (std::size_t i = 0; i < sizes.size(); ++i) f << (i ? ", " : "") << '"' << sizes[i].first << "\": " << sizes[i].second;
    f << "}\n}\n";
  });
}

}  // namespace voxplore::sim
