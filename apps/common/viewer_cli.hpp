// The viewer's command line, shared by voxplore-sim and voxplore-onboard (docs/viewer.md):
// --serve [PORT], --bind ADDR, --serve-wait S, a recording flag (the simulator's --record
// [FILE], the onboard's --record-mcap FILE: its --record is the LCM log) and --view-rate
// NAME=VALUE; then the server, the recording and the live view they ask for, and viewer.json
// at the end.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "voxplore/viz/foxglove_server.hpp"
#include "voxplore/viz/live_view.hpp"
#include "voxplore/viz/mcap_writer.hpp"

namespace voxplore::apps {

struct ViewerArgs {
  std::string serve_port;  ///< "" with --serve alone: 8765
  std::string bind_address = "127.0.0.1";
  double serve_wait_s = 0.0;
  std::string record_path;  ///< "" with the flag alone: the default path
  std::vector<std::string> rates;
  CLI::Option* serve = nullptr;
  CLI::Option* record = nullptr;
};

/// Adds the options to `app`; `record_flag` names the recording option ("--record" taking an
/// optional FILE, or e.g. "--record-mcap" requiring one).
void addViewerOptions(CLI::App& app, ViewerArgs& args, const std::string& record_flag, bool record_value_optional);

struct Viewer {
  std::unique_ptr<viz::FoxgloveServer> server;
  std::unique_ptr<viz::McapWriter> recorder;
  std::unique_ptr<viz::LiveView> view;
  /// Blocks until someone subscribes or --serve-wait has passed (no server: at once).
  void waitForSubscriber(double wait_s) const;
  /// Closes the recording and writes `dir`/viewer.json atomically; returns the console line.
  std::string finish(const std::string& dir, double duration_s);
};

/// What the arguments ask for: nothing (null) without --serve and the recording flag. Prints
/// where it serves and records. Throws Error / InvalidArgument naming what is wrong (a port in
/// use, a bad rate, --view-rate without either).
std::unique_ptr<Viewer> openViewer(const ViewerArgs& args, const std::string& server_name, const std::string& default_record_path);

}  // namespace voxplore::apps
