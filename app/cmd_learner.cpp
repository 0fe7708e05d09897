// `wingman learner [--algo dqn|ddqn|dueling] --run-dir runs/NAME --run-id R`
// The learner process (Ape-X learner): receives the workers' transition batches over DDS into its
// replay buffer, trains the DQN family (learner/q_learning.h) at train.replay_ratio updates per
// received transition, broadcasts versioned weights every launch.weights_every updates, publishes
// metrics (also to metrics.jsonl), evaluates the greedy policy on the held-out starts every
// launch.eval_period_s, writes checkpoints, and stops at train.budget env steps, at
// launch.max_seconds, at launch.target_success, or on SIGINT/SIGTERM. Writes learner.json.
// Training-state checkpoints (learner/learner_state.h) every checkpoint.every_updates and on a
// clean stop; `--resume RUN_DIR` continues a run from its newest readable one (counters, curves in
// metrics.jsonl, weights version and run id continue; the workers reconnect by themselves).
#include <malloc.h>
#include <signal.h>

#include <atomic>
#include <filesystem>

#include "app/command.h"
#include "common/run_dir.h"
#include "launch/learner_cpus_dds.h"
#include "learner/train_config.h"
#include "report/run_eval.h"
#include "transport/learner_process.h"
#include "transport/process.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
// How long a stopping learner may take for its final checkpoint and evaluation once its launcher
// is gone (a launcher waits up to 600 s for one it stops itself).
constexpr double kStopGraceS = 120;

struct LearnerArgs {
  ConfigArgs config;
  std::string algo;
  std::string run_dir;
  std::string run_id;
  std::string resume;  // run folder to continue
  double linger_s = 0;  // after the result: keep the participant until SIGTERM or this long
};

int RunLearner(const LearnerArgs& args) {
  // Fixed malloc thresholds: buffers of 256 KB or more are mapped and unmapped one by one, so the
  // memory a hostile sample took (a rogue's 4 MB of observations) goes back to the system once it
  // is rejected. glibc otherwise raises its threshold to the largest chunk freed, and from then
  // on keeps such buffers in its heaps.
  ::mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  ::mallopt(M_TRIM_THRESHOLD, 1024 * 1024);
  std::vector<std::string> extra;
  if (!args.algo.empty()) extra.push_back("train.algo=" + args.algo);
  ConfigArgs config_args = args.config;
  if (!args.resume.empty() && config_args.file.empty()) {
    config_args.file = (fs::path(args.resume) / "config.yaml").string();
    if (!fs::exists(config_args.file)) {
      throw ConfigError("--resume " + args.resume + ": no config.yaml (not a run folder)");
    }
  }
  AppConfig config = ResolveAppConfig(config_args, extra);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (args.run_id.empty() && args.resume.empty()) {
    throw ConfigError("--run-id is required (it may be left out with --resume)");
  }
  if (config.transport.kind != "dds") {
    throw ConfigError("transport.kind = '" + config.transport.kind +
                      "': the learner process talks to workers over DDS (inproc is `wingman "
                      "train`)");
  }
  const fs::path root = !args.resume.empty()    ? fs::path(args.resume)
                        : args.run_dir.empty() ? fs::path(config.run.dir) / RunDir::NewRunName("learner")
                                               : fs::path(args.run_dir);
  RunDir dir(root);
  SetupLogging("", config.run.log_level);  // the launcher writes our output to logs/learner.log
  if (!fs::exists(dir.config_file())) WriteFileAtomic(dir.config_file(), PrintConfig(config));
  JsonlWriter metrics = dir.OpenMetrics(config.run.tensorboard);
  ::signal(SIGINT, OnSignal);
  ::signal(SIGTERM, OnSignal);
  // Stops (final checkpoint and evaluation) when the launcher is gone, and ends the process if
  // that takes longer than kStopGraceS: nothing of a run outlives its launcher for long.
  const transport::ParentWatch parent_watch(
      g_stop, kStopGraceS, /*any_stop=*/false, "learner",
      transport::SplitLastCpus(config.launch.learner_cpus).rest);
  report::EvalEnvironment eval(config);
  const transport::LearnerProcess process{
      .config = config,
      .dir = dir,
      .run_id = args.run_id,
      .resume = !args.resume.empty(),
      .metrics = metrics,
      .log = transport::LogLearnerProgress,
      .stop = g_stop,
      .eval_env = eval.env,
      .eval_scenarios = eval.set->size(),
      .make_transport =
          [&config](const std::string& run_id, const transport::TransitionSpec& spec) {
            return launch::MakeLearnerTransportOffTrainingCpus(
                config.transport, config.launch.learner_cpus, run_id, spec);
          },
      .linger_s = args.linger_s};
  // A3C / A2C / PPO: transport/on_policy_learner.cpp; the DQN family: transport/dqn_learner.cpp.
  return learner::IsOnPolicyAlgo(config.train.algo) ? transport::RunOnPolicyLearnerProcess(process)
                                                    : transport::RunDqnLearnerProcess(process);
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<LearnerArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algo", args->algo, "dqn | ddqn | dueling | a2c | a3c | ppo (sets train.algo)")
      ->check(CLI::IsMember({"dqn", "ddqn", "dueling", "a2c", "a3c", "ppo"}));
  cmd.add_option("--run-dir", args->run_dir, "run folder (default: run.dir/learner-<date>)");
  cmd.add_option("--run-id", args->run_id,
                 "run id: samples of other runs are ignored (required unless --resume)");
  cmd.add_option("--resume", args->resume,
                 "continue the run in this folder from its newest training-state checkpoint "
                 "(config: its config.yaml unless --config)")
      ->check(CLI::ExistingDirectory);
  cmd.add_option("--linger-s", args->linger_s,
                 "after writing learner.json, keep the DDS participant until SIGTERM or this many "
                 "seconds (wingman launch: the workers stop first)")
      ->check(CLI::Range(0.0, 3600.0));
  return [args] { return RunLearner(*args); };
}

}  // namespace

WINGMAN_COMMAND(learner, "learner",
                "the learner process: trains on the workers' transitions, broadcasts weights", 70,
                Setup);

}  // namespace wingman::app
