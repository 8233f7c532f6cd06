// voxplore-onboard: the flight binary (docs/onboard.md). Depth and odometry in over LCM,
// the map, the planner and the full mission, references out to the flight controller link.
//
//   voxplore-onboard --config onboard.yaml [--out DIR] [--lcm-url URL] [--record LOG]
//   voxplore-onboard --config onboard.yaml --replay LOG [--out DIR]
//   ... [--serve [PORT]] [--bind ADDR] [--record-mcap FILE] [--view-rate NAME=HZ]  (docs/viewer.md)
//
// Exit status: 0 after the mission ended (landed or aborted) or on SIGINT / SIGTERM, with the
// outputs written; 2 for a bad command line or config (the message names the key); 1 when
// the outputs cannot be written or the log cannot be read.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "onboard_config.hpp"
#include "onboard_runtime.hpp"
#include "viewer_cli.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::onboard;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"voxplore-onboard: autonomous exploration on the drone computer"};
  std::string config_path, out_dir = "onboard_out", lcm_url, record, replay;
  double duration_s = 0.0;
  bool quiet = false;
  app.add_option("--config", config_path, "onboard YAML settings")->required();
  app.add_option("--out", out_dir, "folder for map.vxm, reconstruction.ply, transitions.csv, summary.json");
  app.add_option("--lcm-url", lcm_url, "LCM provider (overrides the config's lcm_url)");
  app.add_option("--record", record, "record every message received and sent to this LCM log");
  app.add_option("--replay", replay, "re-run mapping and planning on a recorded log, without a vehicle");
  app.add_option("--duration", duration_s, "stop after this many seconds (0: when the mission ends)")->check(CLI::Range(0.0, 1e6));
  app.add_flag("--quiet", quiet, "no status line");
  apps::ViewerArgs viewer_args;
  apps::addViewerOptions(app, viewer_args, "--record-mcap", false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  OnboardConfig cfg;
  try {
    cfg = loadOnboardConfig(config_path);
    if (!lcm_url.empty()) cfg.lcm_url = lcm_url;
    cfg.validate();
  } catch (const Error& e) {
    std::fprintf(stderr, "voxplore-onboard: %s\n", e.what());
    return 2;
  }
  std::unique_ptr<apps::Viewer> viewer;
  try {
    viewer = apps::openViewer(viewer_args, "voxplore-onboard", "");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "voxplore-onboard: %s\n", e.what());
    return 2;
  }
  if (!replay.empty()) {
    try {
      if (viewer) viewer->waitForSubscriber(viewer_args.serve_wait_s);
      const ReplayResult r = replayLog(cfg, replay, out_dir, viewer ? viewer->view.get() : nullptr);
      if (viewer) std::printf("viewer: %s\n", viewer->finish(out_dir, r.log_duration_s).c_str());
      std::printf("replayed %llu events (%llu fed) covering %.1f s in %.2f s; outputs in %s\n",
                  static_cast<unsigned long long>(r.events), static_cast<unsigned long long>(r.fed), r.log_duration_s,
                  r.wall_s, out_dir.c_str());
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "voxplore-onboard: replay: %s\n", e.what());
      return 1;
    }
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  lcm::LCM lcm(cfg.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "voxplore-onboard: cannot open the LCM provider %s (a multicast route on lo may be missing: "
                         "see docs/onboard.md)\n", cfg.lcm_url.c_str());
    return 1;
  }
  std::unique_ptr<OnboardRuntime> rt;
  try {
    rt = std::make_unique<OnboardRuntime>(cfg, lcm, true, record);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "voxplore-onboard: %s\n", e.what());
    return 1;
  }
  if (viewer) {
    rt->core().setLiveView(viewer->view.get());
    viewer->waitForSubscriber(viewer_args.serve_wait_s);
  }
  rt->start();
  const auto t0 = std::chrono::steady_clock::now();
  FlightState last = FlightState::kPreflight;
  std::chrono::steady_clock::time_point ended{};
  bool has_ended = false;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const FlightState s = rt->core().state();
    if (!quiet && s != last) {
      std::printf("[%8.2f s] %s: %s\n", elapsed, flightStateName(s), rt->core().stateReason().c_str());
      std::fflush(stdout);
    }
    last = s;
    if ((s == FlightState::kLanded || s == FlightState::kAborted) && !has_ended) {
      has_ended = true;
      ended = std::chrono::steady_clock::now();
    }
    // One second after the end, so the last status reaches the station.
    if (has_ended && std::chrono::steady_clock::now() - ended > std::chrono::seconds(1)) break;
    if (duration_s > 0.0 && elapsed >= duration_s) break;
  }
  rt->stop();
  try {
    rt->writeOutputs(out_dir);
    if (viewer)
      std::printf("viewer: %s\n",
                  viewer->finish(out_dir, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "voxplore-onboard: %s\n", e.what());
    return 1;
  }
  if (!quiet) std::printf("%s (%s); outputs in %s\n", rt->core().state() == FlightState::kLanded ? "landed" : flightStateName(rt->core().state()),
                          rt->core().stateReason().c_str(), out_dir.c_str());
  return 0;
}
