// `wingman dashboard [--port 8080] [--run-dir DIR ...] [--record DIR]`: the live training
// dashboard. Passive: it subscribes (best effort) to the run's episode, heartbeat and metrics
// topics on the DDS domain transport.domain_id, reads run folders (a live tail, or a replay of
// finished runs), and serves the page, the event stream and /metrics. It never publishes and
// never writes to a run, except with --record (the one dashboard `wingman launch` starts), which
// appends the episodes and heartbeats it receives to that run folder for replay.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "app/command.h"
#include "common/run_dir.h"
#include "dashboard/hub.h"
#include "dashboard/recorder.h"
#include "dashboard/run_folder.h"
#include "dashboard/server.h"
#include "dashboard/world.h"
#include "planner/maps.h"
#ifdef WINGMAN_HAVE_DASHBOARD_DDS
#include "dashboard/dashboard_dds.h"
#endif

namespace wingman::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }  // only sets a flag

struct DashboardArgs {
  ConfigArgs config;
  int port = -1;
  std::string host;
  std::vector<std::string> run_dirs;
  std::string url_file;
  std::string record_dir;
  std::string run_id;
  bool no_dds = false;
};

// The map of a run, from the resolved config.yaml its launcher wrote (the map spec and options).
std::optional<dashboard::World> LoadRunWorld(const std::filesystem::path& run_dir) {
  const auto file = run_dir / "config.yaml";
  if (!std::filesystem::exists(file)) return std::nullopt;
  const AppConfig run = ResolveConfig<AppConfig>(file.string(), {});
  const planner::VoxelMap map = planner::LoadMap(run.map);
  // The z = 0 layer is the ground when it is fully occupied.
  bool ground = true;
  for (int j = 0; j < map.ny() && ground; ++j) {
    for (int i = 0; i < map.nx() && ground; ++i) ground = map.Occupied(i, j, 0);
  }
  return dashboard::WorldFromOccupancy(map.nx(), map.ny(), map.nz(), map.cell_size(),
                                       map.occupancy(), ground);
}

int RunDashboard(const DashboardArgs& args) {
  std::vector<std::string> sets;
  if (args.port >= 0) sets.push_back("dashboard.port=" + std::to_string(args.port));
  if (!args.host.empty()) sets.push_back("dashboard.host=" + args.host);
  AppConfig config = ResolveAppConfig(args.config, sets);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  SetupLogging({}, config.run.log_level);
  const auto& o = config.dashboard;

#ifdef WINGMAN_HAVE_DASHBOARD_DDS
  const bool use_dds = !args.no_dds;
#else
  const bool use_dds = false;
#endif
  if (args.run_dirs.empty() && !use_dds) {
    std::cerr << "wingman dashboard: nothing to follow: give --run-dir DIR (a run folder, or a "
                 "folder of run folders such as runs/)\n";
    return kExitBadInput;
  }
  if (!args.record_dir.empty() && !use_dds) {
    std::cerr << "wingman dashboard: --record needs the DDS subscriber (drop --no-dds)\n";
    return kExitBadInput;
  }
  if (!args.record_dir.empty() && !std::filesystem::is_directory(args.record_dir)) {
    std::cerr << "wingman dashboard: --record '" << args.record_dir << "' is not a folder\n";
    return kExitBadInput;
  }
  std::vector<std::filesystem::path> dirs;
  for (const auto& d : args.run_dirs) {
    if (!std::filesystem::is_directory(d)) {
      std::cerr << "wingman dashboard: --run-dir '" << d << "' is not a folder\n";
      return kExitBadInput;
    }
    dirs.emplace_back(d);
  }

  dashboard::ModelOptions model;
  model.window = static_cast<size_t>(o.window);
  model.recent_episodes = static_cast<size_t>(o.recent_episodes);
  model.max_points = static_cast<size_t>(o.max_points);
  model.episode_point_period_s = o.episode_point_s;
  model.lost_after_s = o.lost_after_s;
  dashboard::Hub hub(model);
  std::unique_ptr<dashboard::RunRecorder> recorder;
  if (!args.record_dir.empty()) {
    recorder = std::make_unique<dashboard::RunRecorder>(args.record_dir, args.run_id);
  }
#ifdef WINGMAN_HAVE_DASHBOARD_DDS
  std::unique_ptr<dashboard::DashboardSubscriber> subscriber;
  if (use_dds) {
    subscriber = dashboard::MakeDdsDashboardSubscriber(config.transport, hub, recorder.get());
    spdlog::info("dashboard: subscribed to DDS domain {}", config.transport.domain_id);
  }
#endif
  // A run heard both over DDS and from its folder is not counted twice (see dashboard/hub.h).
  dashboard::RunFolderWatcher watcher(dirs, hub, o.poll_s, args.run_id, LoadRunWorld);
  dashboard::DashboardServer server(hub, o);

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const std::string url = server.url();
  std::cout << "dashboard: " << url << std::endl;
  if (!args.url_file.empty()) std::ofstream(args.url_file) << url << "\n";
  spdlog::info("dashboard: following {} run folder(s), serving {}", watcher.runs(), url);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  hub.Stop();
  server.Stop();
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<DashboardArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--port", args->port, "HTTP port (default dashboard.port = 8080; 0: any free)")
      ->check(CLI::Range(0, 65535));
  cmd.add_option("--host", args->host, "HTTP bind address (default dashboard.host)");
  cmd.add_option("--run-dir", args->run_dirs,
                 "run folder to follow, or a folder of run folders (repeatable: runs overlay)")
      ->take_all();
  cmd.add_option("--url-file", args->url_file, "write the page's URL to this file once serving");
  cmd.add_option("--record", args->record_dir,
                 "append received episodes and heartbeats to this run folder (for replay)");
  cmd.add_option("--run-id", args->run_id,
                 "the run id of the one --run-dir (as heard over DDS); with --record, only this "
                 "run's messages are recorded");
  cmd.add_flag("--no-dds", args->no_dds, "do not subscribe to DDS (run folders only)");
  return [args] { return RunDashboard(*args); };
}

}  // namespace

WINGMAN_COMMAND(dashboard, "dashboard",
                "live training dashboard in the browser (curves, workers, world) and /metrics", 60,
                Setup);

}  // namespace wingman::app
