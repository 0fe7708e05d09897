#include "dashboard/dashboard_run.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>

#include "common/app_config.h"
#include "dashboard/run_folder.h"
#include "dashboard/server.h"
#include "dashboard/world.h"
#include "planner/maps.h"

namespace wingman::dashboard {

namespace fs = std::filesystem;

std::string CheckDashboardRun(const DashboardRun& run) {
  if (run.run_dirs.empty() && !run.subscribe) {
    return "nothing to follow: give --run-dir DIR (a run folder, or a folder of run folders such "
           "as runs/)";
  }
  if (!run.record_dir.empty() && !run.subscribe) {
    return "--record needs the DDS subscriber (drop --no-dds)";
  }
  if (!run.record_dir.empty() && !fs::is_directory(run.record_dir)) {
    return "--record '" + run.record_dir + "' is not a folder";
  }
  for (const auto& d : run.run_dirs) {
    if (!fs::is_directory(d)) return "--run-dir '" + d + "' is not a folder";
  }
  return "";
}

ModelOptions ModelOptionsOf(const DashboardOptions& o) {
  ModelOptions model;
  model.window = static_cast<size_t>(o.window);
  model.recent_episodes = static_cast<size_t>(o.recent_episodes);
  model.max_points = static_cast<size_t>(o.max_points);
  model.episode_point_period_s = o.episode_point_s;
  model.lost_after_s = o.lost_after_s;
  return model;
}

std::optional<World> LoadRunWorld(const fs::path& run_dir) {
  const auto file = run_dir / "config.yaml";
  if (!fs::exists(file)) return std::nullopt;
  const AppConfig run = ResolveConfig<AppConfig>(file.string(), {});
  const planner::VoxelMap map = planner::LoadMap(run.map);
  // The z = 0 layer is the ground when it is fully occupied.
  bool ground = true;
  for (int j = 0; j < map.ny() && ground; ++j) {
    for (int i = 0; i < map.nx() && ground; ++i) ground = map.Occupied(i, j, 0);
  }
  return WorldFromOccupancy(map.nx(), map.ny(), map.nz(), map.cell_size(), map.occupancy(), ground);
}

DashboardSummary ServeDashboard(const DashboardRun& run, const std::atomic<bool>& stop) {
  const std::vector<fs::path> dirs(run.run_dirs.begin(), run.run_dirs.end());
  Hub hub(ModelOptionsOf(run.options));
  std::unique_ptr<RunRecorder> recorder;
  if (!run.record_dir.empty()) recorder = std::make_unique<RunRecorder>(run.record_dir, run.run_id);
  std::unique_ptr<DashboardSubscriber> subscriber;
  if (run.subscribe) subscriber = run.subscribe(hub, recorder.get());
  // A run heard both live and from its folder is not counted twice (see dashboard/hub.h).
  RunFolderWatcher watcher(dirs, hub, run.options.poll_s, run.run_id, LoadRunWorld);
  DashboardServer server(hub, run.options);

  DashboardSummary summary{server.url()};
  std::cout << "dashboard: " << summary.url << std::endl;
  if (!run.url_file.empty()) std::ofstream(run.url_file) << summary.url << "\n";
  spdlog::info("dashboard: following {} run folder(s), serving {}", watcher.runs(), summary.url);
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  hub.Stop();
  server.Stop();
  return summary;
}

}  // namespace wingman::dashboard
