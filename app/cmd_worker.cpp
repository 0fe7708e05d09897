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
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "app/command.h"
#include "app/distributed_on_policy.h"
#include "app/learner_env.h"
#include "common/run_dir.h"
#include "learner/exploration.h"
#include "learner/nn/network.h"
#include "transport/process.h"
#include "transport/transport_dds.h"
#include "transport/worker_loop.h"
#include "worker/scenario_file.h"

namespace wingman::app {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
// How long a stopping worker may take (its DDS teardown waits up to 5 s for acknowledgements).
constexpr double kStopGraceS = 15;

// The acting copy of the Q-network; accepts only weights of its own architecture.
class GreedyQPolicy final : public transport::ActingPolicy {
 public:
  explicit GreedyQPolicy(const learner::nn::NetworkSpec& spec)
      : net_(spec), arch_(spec.ToString()) {}
  bool Load(const WeightsMessage& w, std::string* why) override {
    if (w.architecture != arch_ ||
        static_cast<int64_t>(w.params.size()) != net_.parameter_count()) {
      *why = "weights of '" + w.architecture + "' (" + std::to_string(w.params.size()) +
             " parameters), this worker runs '" + arch_ + "' (" +
             std::to_string(net_.parameter_count()) + ")";
      return false;
    }
    net_.SetParameters(w.params);
    return true;
  }
  void Greedy(const float* obs, int num_envs, int32_t* actions) override {
    // obs: [E, obs_dim] row-major = [obs_dim, E] column-major
    net_.GreedyActions(Eigen::Map<const Eigen::MatrixXf>(obs, net_.spec().obs_dim, num_envs),
                       {actions, static_cast<size_t>(num_envs)});
  }

 private:
  learner::nn::QNetwork net_;
  std::string arch_;
};

struct WorkerArgs {
  ConfigArgs config;
  uint32_t id = 0;
  std::string run_id;
  int scenarios_fd = -1;  // the training scenarios, planned already (worker/scenario_file.h)
};

// The training scenarios from the file `wingman worker` left open as descriptor `fd`, closed after.
std::vector<planner::Scenario> TakeScenarios(int fd) {
  const std::string file = "/proc/self/fd/" + std::to_string(fd);
  try {
    std::vector<planner::Scenario> scenarios = worker::ReadScenarioFile(file);
    ::close(fd);
    return scenarios;
  } catch (const worker::ScenarioFileError& e) {
    throw ConfigError(e.what());  // bad input: exit status 2
  }
}

#ifndef WINGMAN_WORKER_ONLY
// Runs build/wingman-worker in this process's place with `scenarios` in a memory file, and
// returns only when that program is not there or cannot be run (the worker then runs here).
void RunWorkerProgram(const std::vector<planner::Scenario>& scenarios) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path program = self.parent_path() / WINGMAN_WORKER_PROGRAM;
  if (ec || ::access(program.c_str(), X_OK) != 0) {
    spdlog::info("no {}: the worker runs in this program", program.string());
    return;
  }
  const int fd = ::memfd_create("wingman-scenarios", 0);  // no MFD_CLOEXEC: the program reads it
  if (fd < 0) {
    spdlog::warn("memfd_create: {}: the worker runs in this program", std::strerror(errno));
    return;
  }
  try {
    worker::WriteScenarioFile(scenarios, "/proc/self/fd/" + std::to_string(fd));
  } catch (const worker::ScenarioFileError& e) {
    spdlog::warn("{}: the worker runs in this program", e.what());
    ::close(fd);
    return;
  }
  // SIGINT and SIGTERM are blocked from the check of g_stop to the exec: a stop asked for while
  // planning ends the worker here, and one that arrives later stays pending across the exec
  // (the signal mask and pending signals are kept) for the new image's handler, which unblocks
  // them once installed (RunWorker). Without this, a SIGTERM caught while planning (the
  // launcher's parent-death signal) set a flag that the exec then threw away, and the worker
  // trained on, an orphan, for as long as anyone let it.
  sigset_t stop_signals, previous;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  ::sigprocmask(SIG_BLOCK, &stop_signals, &previous);
  if (g_stop) {
    ::sigprocmask(SIG_SETMASK, &previous, nullptr);
    ::close(fd);
    spdlog::info("stopped while planning: {} is not started", program.string());
    return;
  }
  spdlog::info("{} training scenarios planned: the worker goes on in {}", scenarios.size(),
               program.string());
  spdlog::default_logger()->flush();
  // argv as given, so that ps and /proc/PID/cmdline still read `wingman worker ...`.
  std::vector<std::string> args = ProgramArguments();
  args.insert(args.end(), {"--scenarios-fd", std::to_string(fd)});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(program.c_str(), argv.data());
  ::sigprocmask(SIG_SETMASK, &previous, nullptr);
  spdlog::warn("could not run {}: {}: the worker runs in this program", program.string(),
               std::strerror(errno));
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
    scenarios = TakeScenarios(args.scenarios_fd);
  } else {
#ifdef WINGMAN_WORKER_ONLY
    throw ConfigError(
        "no --scenarios-fd: this program runs the scenarios that `wingman worker` planned; start "
        "the worker as `wingman worker`");
#else
    if (config.scenarios.mode == "stream") return MakeTrainingFeed(config, args.id);
    scenarios = PlanTrainingScenarios(config);
    RunWorkerProgram(scenarios);
#endif
  }
  auto set = worker::MakeEnvScenarios(std::move(scenarios), TrainingEnvOptions(config));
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
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  ::sigprocmask(SIG_UNBLOCK, &stop_signals, nullptr);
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
  if (IsOnPolicyAlgo(config.train.algo)) {  // A3C / A2C / PPO: app/distributed_on_policy.h
    return RunOnPolicyWorkerProcess(config, args.id, args.run_id, train_set, t0, g_stop);
  }
  const int E = static_cast<int>(config.launch.envs_per_worker);
  worker::EnvBatch env(train_set, E, config.seed + 1000 * (uint64_t{args.id} + 1));
  auto spec = learner::nn::NetworkSpec::From(config.network, env.obs_dim(), env.num_actions());
  // The learner's network (learner::MakeQLearner): dueling is Double DQN with the dueling head.
  // Built from config.network alone, a dueling run's worker rejected every broadcast and acted
  // with its initial weights for the whole run.
  if (config.train.algo == "dueling") spec.head = learner::nn::Head::kDueling;
  GreedyQPolicy policy(spec);

  transport::WorkerLoopOptions o;
  o.worker_id = args.id;
  o.incarnation = static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch() /
                                        std::chrono::nanoseconds(1));
  o.run_id = args.run_id;
  o.batch_transitions = config.transport.batch_transitions;
  o.heartbeat_s = config.transport.heartbeat_s;
  o.path_points = config.launch.path_points;
  o.seed = config.seed + 7919 * (uint64_t{args.id} + 1);
  const auto& ex = config.explore;
  if (config.launch.exploration == "apex") {
    const int actors = static_cast<int>(config.launch.workers) * E;
    o.epsilon.resize(E);
    for (int e = 0; e < E; ++e) {
      o.epsilon[e] = static_cast<float>(learner::ApexEpsilon(static_cast<int>(args.id) * E + e,
                                                             actors, ex.apex_base, ex.apex_alpha));
    }
  } else if (ex.schedule == "apex") {
    o.epsilon.resize(E);
    for (int e = 0; e < E; ++e) {
      o.epsilon[e] = static_cast<float>(learner::ApexEpsilon(e, E, ex.apex_base, ex.apex_alpha));
    }
  } else {
    o.epsilon = {static_cast<float>(ex.epsilon_start)};
    o.epsilon_decay = ex.epsilon_decay;
    o.epsilon_min = ex.epsilon_min;
  }
  o.n_step = config.replay.n_step;  // Ape-X: the actors compute the n-step returns
  o.gamma = config.dqn.gamma;
  auto transport = transport::MakeDdsWorkerTransport(config.transport, args.run_id);
  spdlog::info(
      "worker {} (pid {}): {} training scenarios, {} envs, epsilon {:.4f}..{:.4f}, "
      "ready in {:.1f} s",
      args.id, ::getpid(), train_set->Window(0)->size(), E, o.epsilon.front(), o.epsilon.back(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const transport::WorkerLoopStats s =
      transport::RunWorkerLoop(o, env, &policy, *transport, g_stop);
  spdlog::info(
      "worker {} done: {} env steps, {} episodes, {} batches, {} retries, {} failures, "
      "{} weights loaded ({} rejected, {} refused), policy version {}",
      args.id, s.env_steps, s.episodes, s.batches_sent, s.publish_retries, s.publish_failures,
      s.weights_loaded, s.weights_rejected, transport->refused_weights(), s.policy_version);
  LogFeed(args.id, *train_set);
  return kExitOk;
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
