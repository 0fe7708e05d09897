#include "launch/launch_run.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "common/run_dir.h"
#include "launch/progress.h"
#include "launch/run_children.h"
#include "launch/run_summary.h"
#include "launch/stall_watch.h"
#include "launch/supervisor.h"
#include "report/evaluation.h"
#include "report/run_eval.h"

namespace wingman::launch {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Runs the children until the run ends, flies the test tiers and writes RUN/summary.json.
LaunchSummary Supervise(const LaunchRequest& r, const RunDir& dir, const std::string& run_id,
                        const RunChildrenOptions& children) {
  const AppConfig& config = r.config;
  const std::atomic<bool>& stop = *r.stop;
  const auto t0 = Clock::now();
  Supervisor supervisor(SupervisorOptionsOf(config.launch, !r.resume.empty()),
                        MakeRunChildren(children));
  RunDisplay display(dir.root(), config.launch.workers, config.dashboard.open_browser);
  RunHooks hooks;
  hooks.stop = r.stop;
  hooks.done = LearnerFinished(dir.root() / "learner.json");
  // A worker the learner reports stalled is restarted (launch/stall_watch.h).
  StallWatch stall_watch;
  hooks.on_poll = [&] {
    display.Poll(supervisor.dashboard_running(), supervisor.worker_restarts());
    for (const StallVerdict& v : stall_watch.Check(display.progress().learner,
                                                   supervisor.running_workers(), supervisor.elapsed_s())) {
      supervisor.RestartWorker(v.id, v.reason);
    }
  };
  hooks.on_stopping = [&stop](Termination) {
    std::fprintf(stderr, "\n");
    if (stop) spdlog::info("stopping (signal): the learner finishes with a final evaluation");
  };
  // summary.json, with the test tiers once they are flown.
  nlohmann::json tiers;
  fs::path tiers_checkpoint;
  const auto write_summary = [&](const Summary& supervised, const nlohmann::json& learner) {
    nlohmann::json summary = MakeRunSummary(
        {config.train.algo, config.launch.workers, config.launch.envs_per_worker, Since(t0), stop,
         r.secure, run_id},
        supervised, learner);
    if (!tiers.empty()) report::AddTestTiers(dir, tiers, tiers_checkpoint, &summary);
    WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
    return summary;
  };
  // The test tiers are flown while the dashboard still runs, so that its page shows them: the
  // dashboard reads summary.json every dashboard.poll_s.
  hooks.before_dashboard_stops = [&](Termination) {
    nlohmann::json learner_json;
    std::string why;
    if (stop || !ReadLearnerResult(dir.root() / "learner.json", &learner_json, &why)) {
      return;  // (a missing result is reported below)
    }
    write_summary(supervisor.summary_so_far(), learner_json);  // while the tiers are flown
    tiers_checkpoint = report::TierCheckpoint(dir.root());
    tiers = report::WriteTestTiers(config, dir, tiers_checkpoint);
    if (!tiers.empty() && supervisor.dashboard_running()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(3 * config.dashboard.poll_s + 1.0));
    }
  };
  const Summary supervised = supervisor.Run(hooks);

  LaunchSummary result{dir.root()};
  nlohmann::json learner_json;
  if (std::string why; !ReadLearnerResult(dir.root() / "learner.json", &learner_json, &why)) {
    spdlog::error("the learner wrote no result ({}); see {}", why,
                  (dir.logs_dir() / "learner.log").string());
    return result;
  }
  result.learner_result = true;
  result.summary = write_summary(supervised, learner_json);
  const nlohmann::json& summary = result.summary;
  spdlog::info(
      "done ({}) in {:.0f} s: {} env steps, {} updates, validation success {}; {}",
      summary["stop_reason"].get<std::string>(), Since(t0), summary["env_steps"].dump(),
      summary["updates"].dump(),
      summary["final_eval"].is_object() ? summary["final_eval"]["success_rate"].dump() : "-",
      dir.summary_file().string());
  return result;
}

}  // namespace

fs::path LaunchRunDir(const AppConfig& config, const std::string& resume) {
  if (!resume.empty()) return fs::path(resume);
  const std::string name = config.run.name.empty() ? RunDir::NewRunName("launch") : config.run.name;
  return fs::path(config.run.dir) / name;
}

LaunchSummary RunLaunch(const LaunchRequest& r) {
  const AppConfig& config = r.config;
  if (config.transport.kind != "dds") {
    throw ConfigError("transport.kind = '" + config.transport.kind +
                      "': `wingman launch` runs separate processes over DDS; in one process use "
                      "`wingman train --transport inproc`");
  }
  RunDir dir(LaunchRunDir(config, r.resume));
  SetupLogging(dir.logs_dir() / "launch.log", config.run.log_level);
  // Every process reads this one resolved config: the same seeds, sizes and options everywhere.
  AppConfig printed = config;  // PrintConfig visits the config through a non-const reference
  WriteFileAtomic(dir.config_file(), PrintConfig(printed));
  const std::string run_id = ResolveRunId(dir.root(), !r.resume.empty());
  const RunChildrenOptions children = PrepareRunChildren(
      dir, run_id,
      {config.train.algo, config.launch, config.transport.domain_id, config.transport.qos_file,
       config.dashboard.launch, r.secure, r.credentials});
  return Supervise(r, dir, run_id, children);
}

}  // namespace wingman::launch
