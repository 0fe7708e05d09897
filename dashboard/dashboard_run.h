// `wingman dashboard`'s job: the hub fed by run folders (a live tail, or a replay of finished
// runs) and, when given, a live subscription (DDS: dashboard/dashboard_dds.h), the page, the
// event stream and /metrics served until a stop is asked for. With a record folder (the one
// dashboard `wingman launch` starts) the episodes and heartbeats received are appended there.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dashboard/dashboard_options.h"
#include "dashboard/hub.h"
#include "dashboard/recorder.h"
#include "dashboard/run_model.h"
#include "dashboard/subscriber.h"

namespace wingman::dashboard {

// Subscribes `hub` (and `recorder`, may be null) to the runs' live messages.
using SubscribeFn =
    std::function<std::unique_ptr<DashboardSubscriber>(Hub& hub, RunRecorder* recorder)>;

struct DashboardRun {
  DashboardOptions options;
  std::vector<std::string> run_dirs;  // run folders, or folders of run folders
  std::string url_file;               // the page's URL is written here once serving
  std::string record_dir;             // append the live episodes and heartbeats here
  std::string run_id;                 // the one run folder's run id (and the only one recorded)
  SubscribeFn subscribe;              // empty: run folders only
};

// What is wrong with the request ("" when nothing): nothing to follow, a record folder without
// a subscription, a folder that is not one.
std::string CheckDashboardRun(const DashboardRun& run);

// The hub's options from the `dashboard` config section.
ModelOptions ModelOptionsOf(const DashboardOptions& o);

// The map of a run, from the resolved config.yaml its launcher wrote (its map spec and
// options); nullopt when the folder has none. Throws what loading the map throws.
std::optional<World> LoadRunWorld(const std::filesystem::path& run_dir);

struct DashboardSummary {
  std::string url;  // where the page was served
};

// Serves a checked request (CheckDashboardRun) until `stop`; prints "dashboard: URL" on stdout
// once serving.
DashboardSummary ServeDashboard(const DashboardRun& run, const std::atomic<bool>& stop);

}  // namespace wingman::dashboard
