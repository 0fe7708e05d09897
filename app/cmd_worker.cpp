// `wingman worker --id I [--run-id R]`
// One worker process (Ape-X actor): its own EnvBatch of E environments on FM²-planned training
// scenarios (env e of worker I seeded from seed + 1000 (I + 1) + e), epsilon-greedy acting with the
// latest broadcast weights (Ape-X eps_i per environment by default), transition batches,
// heartbeats and one summary per finished episode over DDS (transport/worker_loop.h).
// Normally started by `wingman launch`; it stops on SIGINT/SIGTERM.
//
// build/wingman plans the worker's training scenarios (FM², Ceres) and then runs build/wingman-worker
// in its place (exec: the same process), this sub-command built without the planner, the learner
// commands and the dashboard, handing it the scenarios in a memory file (worker/scenario_file.h).
// The worker process then maps none of the code and libraries it no longer runs: docs/memory.md.
#include <malloc.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "app/command.h"
#include "common/run_dir.h"
#include "learner/train_config.h"
#include "transport/process.h"
#include "transport/transport_dds.h"
#include "transport/worker_process.h"
#include "worker/env_batch.h"
#include "worker/scenario_file.h"
#include "worker/training_feed.h"
#ifndef WINGMAN_WORKER_ONLY
#include "worker/training_scenarios.h"
#endif

namespace wingman::app {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
// How long a stopping worker may take (its DDS teardown waits up to 5 s for acknowledgements).
constexpr double kStopGraceS = 15;

struct WorkerArgs {
  ConfigArgs config;
  uint32_t id = 0;
  std::string run_id;
  int scenarios_fd = -1;  // the training scenarios, planned already (worker/scenario_file.h)
};

#ifndef WINGMAN_WORKER_ONLY
// Runs build/wingman-worker in this process's place with `scenarios` in a memory file, and
// returns only when that program is not there or cannot be run (the worker then runs here).
void RunWorkerProgram(const std::vector<planner::Scenario>& scenarios) {
  std::string program;
  if (!transport::FindSiblingProgram(WINGMAN_WORKER_PROGRAM, &program)) {
    spdlog::info("no {}: the worker runs in this program", program);
    return;
  }
  int fd = -1;
  try {
    fd = worker::WriteScenarioMemoryFile(scenarios);
  } catch (const worker::ScenarioFileError& e) {
    spdlog::warn("{}: the worker runs in this program", e.what());
    return;
  }
  // argv as given, so that ps and /proc/PID/cmdline still read `wingman worker ...`.
  std::vector<std::string> args = ProgramArguments();
  args.insert(args.end(), {"--scenarios-fd", std::to_string(fd)});
  // A stop asked for while planning ends the worker here; one that comes later is held back for
  // the new image (transport/process.h).
  const transport::ExecOutcome outcome = transport::ExecUnlessStopped(program, args, g_stop, [&] {
    spdlog::info("{} training scenarios planned: the worker goes on in {}", scenarios.size(), program);
    spdlog::default_logger()->flush();
  });
  if (outcome == transport::ExecOutcome::kStopped) {
    spdlog::info("stopped while planning: {} is not started", program);
  } else {
    spdlog::warn("could not run {}: {}: the worker runs in this program", program, std::strerror(errno));
  }
  ::close(fd);
}
#endif

// The worker's training scenarios. scenarios.mode = library: those handed over in
// args.scenarios_fd, or (build/wingman) planned here and then run in build/wingman-worker when it
// is there. stream: this worker's stream of fresh cities, planned while it trains, in this
// program (it needs the planner).
std::shared_ptr<worker::ScenarioFeed> TrainingScenarios(const AppConfig& config, const WorkerArgs& args) {
  std::vector<planner::Scenario> scenarios;
  if (args.scenarios_fd >= 0) {
    try {
      scenarios = worker::TakeScenarioFile(args.scenarios_fd);
    } catch (const worker::ScenarioFileError& e) {
      throw ConfigError(e.what());  // bad input: exit status 2
    }
  } else {
#ifdef WINGMAN_WORKER_ONLY
    throw ConfigError(
        "no --scenarios-fd: this program runs the scenarios that `wingman worker` planned; start "
        "the worker as `wingman worker`");
#else
    if (config.scenarios.mode == "stream") return worker::MakeTrainingFeed(config, args.id);
    scenarios = worker::PlanTrainingScenarios(config);
    RunWorkerProgram(scenarios);
#endif
  }
  auto set = worker::MakeEnvScenarios(std::move(scenarios), worker::TrainingEnvOptions(config));
  ::malloc_trim(0);
  return std::make_shared<worker::ScenarioFeed>(std::move(set));
}

int RunWorker(const WorkerArgs& args) {
  AppConfig config = ResolveAppConfig(args.config);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (config.transport.kind != "dds") {
    throw ConfigError("transport.kind = '" + config.transport.kind +
                      "': a worker process talks to the learner over DDS (inproc is `wingman "
                      "train`)");
  }
  if (args.id >= config.launch.workers) {
    throw ConfigError("--id " + std::to_string(args.id) +
                      ": must be below launch.workers = " + std::to_string(config.launch.workers));
  }
  SetupLogging("", config.run.log_level);  // the launcher writes our output to logs/worker-I.log
  ::signal(SIGINT, OnSignal);
  ::signal(SIGTERM, OnSignal);
  // A stop signal held back across the exec of build/wingman-worker (RunWorkerProgram) is
  // delivered now, to the handler just installed.
  transport::UnblockStopSignals();
  // Second line of defence: stops when the launcher is gone, and ends the process if a stop
  // takes longer than the launcher would wait before its SIGKILL.
  const transport::ParentWatch parent_watch(g_stop, kStopGraceS, /*any_stop=*/true, "worker");
  const auto t0 = std::chrono::steady_clock::now();
  if (args.scenarios_fd < 0) {
    spdlog::info("worker {} (pid {}): preparing its training scenarios", args.id, ::getpid());
  }
  auto train_set = TrainingScenarios(config, args);
  if (g_stop) {
    spdlog::info("worker {}: stopped before it started", args.id);
    return kExitOk;
  }
  const int E = static_cast<int>(config.launch.envs_per_worker);
  worker::EnvBatch env(train_set, E, config.seed + 1000 * (uint64_t{args.id} + 1));
  const transport::WorkerProcess process{
      .config = config,
      .id = args.id,
      .run_id = args.run_id,
      .env = env,
      .train_scenarios = train_set->Window(0)->size(),
      .t0 = t0,
      .stop = g_stop,
      .make_transport =
          [&] { return transport::MakeDdsWorkerTransport(config.transport, args.run_id); }};
  // A3C / A2C / PPO: transport/on_policy_actor.cpp; the DQN family: transport/dqn_worker.cpp.
  const int status = learner::IsOnPolicyAlgo(config.train.algo)
                         ? transport::RunOnPolicyWorkerProcess(process)
                         : transport::RunDqnWorkerProcess(process);
  worker::LogFeed(args.id, *train_set);
  return status;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<WorkerArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--id", args->id, "worker id (0 .. launch.workers - 1): seeds its environments")
      ->required();
  cmd.add_option("--run-id", args->run_id, "run id: samples of other runs are ignored")->required();
  cmd.add_option("--scenarios-fd", args->scenarios_fd,
                 "the training scenarios, planned already, in this open file (set by `wingman "
                 "worker` when it runs build/wingman-worker)")
      ->group("");  // not for users
  return [args] { return RunWorker(*args); };
}

}  // namespace

WINGMAN_COMMAND(worker, "worker",
                "one worker process: environments + epsilon-greedy acting, publishes over DDS", 71,
                Setup);

}  // namespace wingman::app
