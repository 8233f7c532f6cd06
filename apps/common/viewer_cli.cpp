#include "viewer_cli.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::apps {

namespace fs = std::filesystem;

void addViewerOptions(CLI::App& app, ViewerArgs& a, const std::string& record_flag, bool record_value_optional) {
  a.serve = app.add_option("--serve", a.serve_port,
                           "serve the run live to Foxglove or Lichtblick (Foxglove WebSocket protocol) on this port "
                           "(default 8765; 0: any free port, printed)")
                ->expected(0, 1);
  app.add_option("--bind", a.bind_address, "with --serve: the address to listen on")->capture_default_str();
  app.add_option("--serve-wait", a.serve_wait_s, "with --serve: before flying, wait up to this many seconds for a viewer")
      ->check(CLI::Range(0.0, 3600.0));
  a.record = app.add_option(record_flag, a.record_path,
                            record_value_optional ? "record the viewer's channels to this MCAP file (default: <out>/run.mcap)"
                                                  : "record the viewer's channels to this MCAP file");
  if (record_value_optional) a.record->expected(0, 1);
  app.add_option("--view-rate", a.rates,
                 "with --serve or " + record_flag + ": NAME=HZ of a channel (tf, map, frontiers, depth, status, time; 0: "
                 "off), or depth_decimation=N; repeatable");
}

std::unique_ptr<Viewer> openViewer(const ViewerArgs& a, const std::string& server_name, const std::string& default_record_path) {
  const bool serve = a.serve && a.serve->count() > 0, record = a.record && a.record->count() > 0;
  if (!serve && !record) {
    if (!a.rates.empty()) throw InvalidArgument("--view-rate sets the viewer's rates: it needs --serve or a recording");
    return nullptr;
  }
  viz::LiveViewConfig vc;
  for (const std::string& kv : a.rates) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) throw InvalidArgument("--view-rate '" + kv + "': expected NAME=VALUE");
    vc.set(kv.substr(0, eq), kv.substr(eq + 1));
  }
  auto v = std::make_unique<Viewer>();
  if (serve) {
    viz::FoxgloveServerOptions so;
    so.name = server_name;
    so.bind_address = a.bind_address;
    so.port = viz::parsePort(a.serve_port.empty() ? "8765" : a.serve_port, "--serve");
    v->server = std::make_unique<viz::FoxgloveServer>(so);
    std::printf("viewer: ws://%s:%u (Foxglove WebSocket; docs/viewer.md)\n", a.bind_address.c_str(), v->server->port());
  }
  if (record) {
    const std::string path = a.record_path.empty() ? default_record_path : a.record_path;
    if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path());
    v->recorder = std::make_unique<viz::McapWriter>(path);
    std::printf("recording the viewer's channels to %s\n", path.c_str());
  }
  v->view = std::make_unique<viz::LiveView>(vc, v->server.get(), v->recorder.get());
  std::fflush(stdout);
  return v;
}

void Viewer::waitForSubscriber(double wait_s) const {
  if (!server || wait_s <= 0.0) return;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (server->subscriptions() == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::printf("viewer: %s\n", server->subscriptions() > 0 ? "subscribed, flying" : "no viewer yet, flying");
  std::fflush(stdout);
}

std::string Viewer::finish(const std::string& dir, double duration_s) {
  if (recorder) {
    try {
      recorder->close();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "viewer: the recording failed: %s\n", e.what());
    }
  }
  fs::create_directories(dir);
  writeFileAtomically((fs::path(dir) / "viewer.json").string(),
                      viz::viewerStatsJson(*view, server.get(), recorder.get(), duration_s));
  return viz::viewerStatsLine(*view, server.get(), recorder.get(), duration_s);
}

}  // namespace voxplore::apps
