// `wingman launch [--algo ddqn] [--workers N] [--envs-per-worker E]`
// The everyday command: the learner, N worker processes and the live dashboard (sub-commands of
// this executable, output in the run folder's logs/), one progress line for the whole run, until
// Ctrl-C or the learner's budget or target success rate; then RUN/summary.json. With no
// arguments: DDQN with launch.workers workers. `--resume RUN_DIR` continues a stopped run (same
// run id, counters, metrics.jsonl); `--secure` gives every process its role's DDS-Security
// identity (launch/secure_profiles.h). Restarts and the stop order: launch/supervisor.h; workers
// the learner reports stalled: launch/stall_watch.h.
#include <signal.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "app/command.h"
#include "report/run_eval.h"
#include "common/run_dir.h"
#include "launch/progress.h"
#include "launch/run_children.h"
#include "launch/run_summary.h"
#include "launch/stall_watch.h"
#include "launch/supervisor.h"
#include "transport/process.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct LaunchArgs {
  ConfigArgs config;
  std::string algo;
  uint32_t workers = 0;
  uint32_t envs_per_worker = 0;
  std::string resume;       // run folder to continue (its config.yaml, run id, checkpoints)
  bool secure = false;      // DDS-Security (launch/secure_profiles.h)
  std::string credentials;  // with --secure: credentials folder (default: made in RUN/credentials)
  bool no_dashboard = false;
};

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The command-line options as --set overrides; with --resume, the run folder's config.yaml.
AppConfig ResolveLaunchConfig(const LaunchArgs& args) {
  std::vector<std::string> extra;
  if (!args.algo.empty()) extra.push_back("train.algo=" + args.algo);
  if (args.workers > 0) extra.push_back("launch.workers=" + std::to_string(args.workers));
  if (args.envs_per_worker > 0) {
    extra.push_back("launch.envs_per_worker=" + std::to_string(args.envs_per_worker));
  }
  if (args.no_dashboard) extra.push_back("dashboard.launch=false");
  ConfigArgs config_args = args.config;
  if (!args.resume.empty()) {
    if (config_args.file.empty())
      config_args.file = (fs::path(args.resume) / "config.yaml").string();
    if (!fs::exists(config_args.file)) {
      throw ConfigError("--resume " + args.resume + ": no config.yaml (not a run folder)");
    }
  }
  return ResolveAppConfig(config_args, extra);
}

// Runs the children until the run ends, flies the test tiers and writes RUN/summary.json.
int Supervise(const LaunchArgs& args, const AppConfig& config, const RunDir& dir,
              const std::string& run_id, const launch::RunChildrenOptions& children) {
  ::signal(SIGINT, OnSignal);
  ::signal(SIGTERM, OnSignal);
  ::signal(SIGPIPE, SIG_IGN);
  const auto t0 = Clock::now();
  launch::Supervisor supervisor(launch::SupervisorOptionsOf(config.launch, !args.resume.empty()),
                                launch::MakeRunChildren(children));
  launch::RunDisplay display(dir.root(), config.launch.workers, config.dashboard.open_browser);
  launch::RunHooks hooks;
  hooks.stop = &g_stop;
  hooks.done = launch::LearnerFinished(dir.root() / "learner.json");
  // A worker the learner reports stalled is restarted (launch/stall_watch.h).
  launch::StallWatch stall_watch;
  hooks.on_poll = [&] {
    display.Poll(supervisor.dashboard_running(), supervisor.worker_restarts());
    for (const launch::StallVerdict& v : stall_watch.Check(
             display.progress().learner, supervisor.running_workers(), supervisor.elapsed_s())) {
      supervisor.RestartWorker(v.id, v.reason);
    }
  };
  hooks.on_stopping = [](launch::Termination) {
    std::fprintf(stderr, "\n");
    if (g_stop) spdlog::info("stopping (signal): the learner finishes with a final evaluation");
  };
  // summary.json, with the test tiers once they are flown.
  nlohmann::json tiers;
  std::filesystem::path tiers_checkpoint;
  const auto write_summary = [&](const launch::Summary& supervised, const nlohmann::json& learner) {
    nlohmann::json summary = launch::MakeRunSummary(
        {config.train.algo, config.launch.workers, config.launch.envs_per_worker, Since(t0),
         g_stop, args.secure, run_id},
        supervised, learner);
    if (!tiers.empty()) report::AddTestTiers(dir, tiers, tiers_checkpoint, &summary);
    WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
    return summary;
  };
  // The test tiers are flown while the dashboard still runs, so that its page shows them: the
  // dashboard reads summary.json every dashboard.poll_s.
  hooks.before_dashboard_stops = [&](launch::Termination) {
    nlohmann::json learner_json;
    std::string why;
    if (g_stop || !launch::ReadLearnerResult(dir.root() / "learner.json", &learner_json, &why)) {
      return;  // (a missing result is reported below)
    }
    write_summary(supervisor.summary_so_far(), learner_json);  // while the tiers are flown
    tiers_checkpoint = report::TierCheckpoint(dir.root());
    tiers = report::WriteTestTiers(config, dir, tiers_checkpoint);
    if (!tiers.empty() && supervisor.dashboard_running()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(3 * config.dashboard.poll_s + 1.0));
    }
  };
  const launch::Summary supervised = supervisor.Run(hooks);

  nlohmann::json learner_json;
  if (std::string why;
      !launch::ReadLearnerResult(dir.root() / "learner.json", &learner_json, &why)) {
    spdlog::error("the learner wrote no result ({}); see {}", why,
                  (dir.logs_dir() / "learner.log").string());
    return kExitFailure;
  }
  const nlohmann::json summary = write_summary(supervised, learner_json);
  spdlog::info(
      "done ({}) in {:.0f} s: {} env steps, {} updates, validation success {}; {}",
      summary["stop_reason"].get<std::string>(), Since(t0), summary["env_steps"].dump(),
      summary["updates"].dump(),
      summary["final_eval"].is_object() ? summary["final_eval"]["success_rate"].dump() : "-",
      dir.summary_file().string());
  return kExitOk;
}

int RunLaunch(const LaunchArgs& args) {
  AppConfig config = ResolveLaunchConfig(args);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (config.transport.kind != "dds") {
    throw ConfigError("transport.kind = '" + config.transport.kind +
                      "': `wingman launch` runs separate processes over DDS; in one process use "
                      "`wingman train --transport inproc`");
  }
  const std::string name = !args.resume.empty()      ? fs::path(args.resume).filename().string()
                           : config.run.name.empty() ? RunDir::NewRunName("launch")
                                                     : config.run.name;
  RunDir dir(args.resume.empty() ? fs::path(config.run.dir) / name : fs::path(args.resume));
  SetupLogging(dir.logs_dir() / "launch.log", config.run.log_level);
  // Every process reads this one resolved config: the same seeds, sizes and options everywhere.
  WriteFileAtomic(dir.config_file(), PrintConfig(config));
  const std::string run_id = launch::ResolveRunId(dir.root(), !args.resume.empty());
  const launch::RunChildrenOptions children = launch::PrepareRunChildren(
      dir, run_id,
      {config.train.algo, config.launch, config.transport.domain_id, config.transport.qos_file,
       config.dashboard.launch, args.secure, args.credentials});
  return Supervise(args, config, dir, run_id, children);
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<LaunchArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algo", args->algo, "dqn | ddqn | dueling | a2c | a3c | ppo (sets train.algo)")
      ->check(CLI::IsMember({"dqn", "ddqn", "dueling", "a2c", "a3c", "ppo"}));
  cmd.add_option("--workers", args->workers, "worker processes (sets launch.workers)")
      ->check(CLI::Range(1, 256));
  cmd.add_option("--envs-per-worker", args->envs_per_worker,
                 "environments per worker (sets launch.envs_per_worker)")
      ->check(CLI::Range(1, 4096));
  cmd.add_option("--resume", args->resume,
                 "continue the run in this folder: its config.yaml and run id, the learner from "
                 "its newest training-state checkpoint, metrics.jsonl appended")
      ->check(CLI::ExistingDirectory);
  cmd.add_flag("--secure", args->secure,
               "DDS-Security: one identity per role (deploy/security), file:// URIs in a profile "
               "file per role under RUN/security");
  cmd.add_option("--credentials", args->credentials,
                 "with --secure: a make-credentials folder (default: made once in RUN/credentials)")
      ->check(CLI::ExistingDirectory);
  cmd.add_flag("--no-dashboard", args->no_dashboard,
               "do not start the live dashboard (sets dashboard.launch = false)");
  return [args] { return RunLaunch(*args); };
}

}  // namespace

WINGMAN_COMMAND(launch, "launch",
                "distributed training: the learner and N worker processes over DDS, one run folder",
                60, Setup);

}  // namespace wingman::app
