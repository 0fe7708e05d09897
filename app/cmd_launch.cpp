// `wingman launch [--algo ddqn] [--workers N] [--envs-per-worker E]`
// The everyday command: the learner, N worker processes and the live dashboard (sub-commands of
// this executable, output in the run folder's logs/), one progress line for the whole run, until
// Ctrl-C or the learner's budget or target success rate; then RUN/summary.json. With no
// arguments: DDQN with launch.workers workers. `--resume RUN_DIR` continues a stopped run (same
// run id, counters, metrics.jsonl); `--secure` gives every process its role's DDS-Security
// identity (launch/secure_profiles.h). Restarts and the stop order: launch/supervisor.h; workers
// the learner reports stalled: launch/stall_watch.h.
#include <signal.h>

#include <atomic>
#include <filesystem>

#include "app/command.h"
#include "launch/launch_run.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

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

int RunLaunch(const LaunchArgs& args) {
  AppConfig config = ResolveLaunchConfig(args);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  ::signal(SIGINT, OnSignal);
  ::signal(SIGTERM, OnSignal);
  ::signal(SIGPIPE, SIG_IGN);
  const launch::LaunchSummary summary = launch::RunLaunch(
      {std::move(config), args.resume, args.secure, args.credentials, &g_stop});
  return summary.learner_result ? kExitOk : kExitFailure;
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
