// `wingman dashboard [--port 8080] [--run-dir DIR ...] [--record DIR]`: the live training
// dashboard. Passive: it subscribes (best effort) to the run's episode, heartbeat and metrics
// topics on the DDS domain transport.domain_id, reads run folders (a live tail, or a replay of
// finished runs), and serves the page, the event stream and /metrics. It never publishes and
// never writes to a run, except with --record (the one dashboard `wingman launch` starts), which
// appends the episodes and heartbeats it receives to that run folder for replay.
#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "app/command.h"
#include "dashboard/dashboard_run.h"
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

int RunDashboard(const DashboardArgs& args) {
  std::vector<std::string> sets;
  if (args.port >= 0) sets.push_back("dashboard.port=" + std::to_string(args.port));
  if (!args.host.empty()) sets.push_back("dashboard.host=" + args.host);
  AppConfig config = ResolveAppConfig(args.config, sets);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  SetupLogging({}, config.run.log_level);
  dashboard::DashboardRun run{config.dashboard, args.run_dirs, args.url_file, args.record_dir,
                              args.run_id, nullptr};
#ifdef WINGMAN_HAVE_DASHBOARD_DDS
  if (!args.no_dds) run.subscribe = dashboard::DdsSubscription(config.transport);
#endif
  if (const std::string error = dashboard::CheckDashboardRun(run); !error.empty()) {
    std::cerr << "wingman dashboard: " << error << "\n";
    return kExitBadInput;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  dashboard::ServeDashboard(run, g_stop);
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
