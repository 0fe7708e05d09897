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
#include <spdlog/spdlog.h>

#include <atomic>
#include <filesystem>
#include <random>

#include "app/command.h"
#include "app/distributed_on_policy.h"
#include "app/learner_env.h"
#include "learner/best_checkpoint.h"
#include "app/learner_resume.h"
#include "common/run_dir.h"
#include "launch/learner_cpus_dds.h"
#include "learner/learner_state.h"
#include "learner/nn/checkpoint.h"
#include "transport/learner_service.h"
#include "transport/process.h"
#include "transport/transport_dds.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
// How long a stopping learner may take for its final checkpoint and evaluation once its launcher
// is gone (a launcher waits up to 600 s for one it stops itself).
constexpr double kStopGraceS = 120;

// The learning core's objects (QLearner, ReplayBuffer) behind the learner service's Trainer.
class DqnTrainer final : public transport::Trainer {
 public:
  DqnTrainer(const AppConfig& config, const learner::nn::NetworkSpec& spec)
      : config_(config),
        learner_(learner::MakeQLearner(config.train.algo, config.dqn, spec,
                                       learner::nn::ParseInit(config.network.init),
                                       config.seed + 1)),
        replay_(spec.obs_dim, config.replay),
        rng_(config.seed + 3),
        warmup_(std::max<int64_t>(config.train.learning_starts, config.dqn.batch_size)) {}

  void Observe(const TransitionBatch& batch) override {
    replay_.Add(batch);
    received_ += batch.count;
  }
  bool Ready() const override { return replay_.size() >= warmup_; }
  void Update() override {
    const double progress =
        std::min(1.0, static_cast<double>(received_) / static_cast<double>(config_.train.budget));
    const double beta = config_.replay.beta0 + (1.0 - config_.replay.beta0) * progress;
    replay_.Sample(config_.dqn.batch_size, beta, rng_, &batch_);
    const learner::UpdateMetrics m = learner_->Update(batch_);
    window_.Add(m);
    if (m.accepted && replay_.prioritized())
      replay_.UpdatePriorities(batch_.indices, learner_->td_abs());
  }
  std::vector<float> Params() const override {
    const auto p = learner_->online().parameters();
    return {p.begin(), p.end()};
  }
  std::string Architecture() const override { return learner_->online().spec().ToString(); }
  // The learner's network, which may differ from config.network (dueling sets the head).
  const learner::nn::NetworkSpec& spec() const { return learner_->online().spec(); }
  std::vector<std::pair<std::string, double>> TakeMetrics() override {
    const learner::UpdateMetrics m = window_.Mean();
    std::vector<std::pair<std::string, double>> out = {
        {"loss", m.loss},
        {"q_taken", m.q_taken},
        {"td_target", m.target},
        {"td_abs", m.td_abs},
        {"grad_norm", m.grad_norm},
        {"window_updates", static_cast<double>(window_.count())},
        {"rejected_updates", static_cast<double>(learner_->rejected_batches())},
        {"replay_size", static_cast<double>(replay_.size())},
        {"replay_rejected", static_cast<double>(replay_.rejected())}};
    window_.Clear();
    return out;
  }
  std::string Checkpoint(const std::string& dir, uint64_t updates) override {
    const fs::path file = fs::path(dir) / ("update-" + std::to_string(updates) + ".wnet");
    const std::string meta = nlohmann::json{
        {"algo", config_.train.algo},
        {"learner", learner_->name()},
        {"env_steps", received_},
        {"updates", updates},
        {"observation", config_.env.observation},
        {"collision", config_.env.collision},
        {"seed", config_.seed}}.dump();
    learner::nn::SaveCheckpoint(file, learner_->online(), meta);
    learner::nn::SaveCheckpoint(fs::path(dir) / "final.wnet", learner_->online(), meta);
    return file.string();
  }
  int64_t replay_memory_bytes() const { return replay_.memory_bytes(); }

  // The full training state with the service's counters (and the run id) in section "meta".
  learner::StateFile SaveState(const transport::LearnerCounters& c, const std::string& run_id) {
    learner::StateFile file;
    file.Put("meta", nlohmann::json{{"run_id", run_id},
                                    {"algo", config_.train.algo},
                                    {"env_steps", c.env_steps},
                                    {"updates", c.updates},
                                    {"version", c.version},
                                    {"episodes", c.episodes},
                                    {"wall_s", c.wall_s},
                                    {"received", received_},
                                    {"seed", config_.seed},
                                    {"exploration", config_.launch.exploration},
                                    {"replay", config_.checkpoint.replay}}
                         .dump());
    learner::PutQLearner(*learner_, &file);
    learner::PutRng("rng.sample", rng_, &file);
    if (config_.checkpoint.replay) learner::PutReplay(replay_, &file);
    return file;
  }
  // Restores what SaveState wrote; returns whether the replay buffer came back too.
  bool RestoreState(const learner::StateFile& file, const nlohmann::json& meta) {
    learner::RestoreQLearner(file, learner_.get());
    learner::RestoreRng(file, "rng.sample", &rng_);
    received_ = meta.at("received").get<uint64_t>();
    if (!file.Has("replay")) return false;
    learner::RestoreReplay(file, learner_->online().spec().num_actions, &replay_);
    return true;
  }

 private:
  const AppConfig& config_;
  std::unique_ptr<learner::QLearner> learner_;
  learner::ReplayBuffer replay_;
  std::mt19937_64 rng_;
  int64_t warmup_;
  uint64_t received_ = 0;
  learner::Batch batch_;
  learner::MetricsWindow window_;
};

struct LearnerArgs {
  ConfigArgs config;
  std::string algo;
  std::string run_dir;
  std::string run_id;
  std::string resume;  // run folder to continue
  double linger_s = 0;  // after the result: keep the participant until SIGTERM or this long
};

void LogProgress(const nlohmann::json& rec) {
  if (rec["type"] == "eval") {
    spdlog::info("evaluation ({}) at {} env steps: success {:.3f}", rec["kind"].get<std::string>(),
                 rec["env_steps"].get<uint64_t>(), rec["eval"]["success_rate"].get<double>());
    return;
  }
  const auto& inbox = rec["inbox"];
  spdlog::info(
      "t {:.0f} s  env steps {} ({:.0f}/s)  updates {} ({:.0f}/s)  v{}  episodes {}  "
      "train success {:.2f}  workers alive {}  lost {}  rejected {}",
      rec["wall_s"].get<double>(), rec["env_steps"].get<uint64_t>(),
      rec["env_steps_per_s"].get<double>(), rec["updates"].get<uint64_t>(),
      rec["updates_per_s"].get<double>(), rec["version"].get<uint64_t>(),
      rec["episodes"].get<uint64_t>(), rec["train_success_rate"].get<double>(),
      inbox["workers_alive"].get<uint64_t>(), inbox["lost_batches"].get<uint64_t>(),
      inbox["rejected_total"].get<uint64_t>());
}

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
  if (IsOnPolicyAlgo(config.train.algo)) {  // A3C / A2C / PPO: app/distributed_on_policy.h
    return RunOnPolicyLearnerProcess(config, dir, args.run_id, !args.resume.empty(), metrics,
                                     LogProgress, g_stop, args.linger_s);
  }

  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  auto eval_set = MakeEvalScenarioSet(library, config);
  const int eval_envs = static_cast<int>(std::min<int64_t>(config.eval.envs, config.eval.episodes));
  worker::EnvBatch eval_env(eval_set, eval_envs, config.seed + 1000003,
                            worker::ScenarioOrder::kCycle);
  const auto spec =
      learner::nn::NetworkSpec::From(config.network, eval_set->obs_dim(), worker::kNumActions);
  DqnTrainer trainer(config, spec);
  std::string run_id = args.run_id;
  Resumed resumed;
  if (!args.resume.empty()) {
    resumed = ResumeTrainer(dir, config, config.launch.weights_every, &run_id,
                            [&](const learner::StateFile& f, const nlohmann::json& meta,
                                uint64_t) { return trainer.RestoreState(f, meta); });
    metrics.Write(resumed.record);
  }
  learner::nn::QNetwork eval_net(trainer.spec());  // not `spec`: dueling has its own head
  learner::BestCheckpoint best(dir.checkpoints_dir());
  transport::Evaluator evaluate = [&](const std::vector<float>& params) {
    eval_net.SetParameters(params);
    nlohmann::json j = learner::Evaluate(eval_net, eval_env, config.eval.episodes).ToJson();
    j["set"] = config.eval.set;
    best.Offer(j.value("success_rate", 0.0), [&](const fs::path& f) {
      learner::nn::SaveCheckpoint(f, eval_net, nlohmann::json{{"chosen_by", config.eval.set}}.dump());
    });
    return j;
  };

  auto transport = launch::MakeLearnerTransportOffTrainingCpus(
      config.transport, config.launch.learner_cpus, run_id,
      transport::TransitionSpec{static_cast<uint32_t>(spec.obs_dim),
                                static_cast<uint32_t>(spec.num_actions), 4096});
  spdlog::info("learner {} (run {}): {} on {}, {} {} scenarios for evaluation, replay {} MB",
               dir.root().string(), run_id, config.train.algo, spec.ToString(),
               eval_set->size(), config.eval.set, trainer.replay_memory_bytes() >> 20);

  transport::LearnerServiceOptions o;
  o.run_id = run_id;
  o.weights_every = config.launch.weights_every;
  o.replay_ratio = config.train.replay_ratio;
  o.max_env_steps = static_cast<uint64_t>(config.train.budget);
  o.max_seconds = config.launch.max_seconds;
  o.metrics_period_s = config.launch.metrics_period_s;
  o.eval_period_s = config.launch.eval_period_s;
  o.target_success = config.launch.target_success;
  o.checkpoint_dir = dir.checkpoints_dir().string();
  // train.checkpoint_every is in env steps; at replay_ratio updates per step that many updates.
  o.checkpoint_every =
      config.train.checkpoint_every > 0
          ? std::max<uint64_t>(1, config.train.checkpoint_every * config.train.replay_ratio)
          : 0;
  SetStateCheckpoints(dir, config, resumed, &o, [&](const transport::LearnerCounters& c) {
    return trainer.SaveState(c, run_id);
  });
  const transport::LearnerServiceResult r = transport::RunLearnerService(
      o, &trainer, *transport, evaluate,
      [&](const nlohmann::json& rec) {
        metrics.Write(rec);
        LogProgress(rec);
      },
      g_stop);
  const nlohmann::json result = {
      {"algo", config.train.algo},    {"env_steps", r.env_steps},
      {"updates", r.updates},         {"version", r.version},
      {"episodes", r.episodes},       {"wall_s", r.wall_s},
      {"stop_reason", r.stop_reason}, {"time_to_success_s", r.time_to_success},
      {"final_eval", r.final_eval},   {"transport", transport::InboxJson(transport->inbox())}};
  WriteFileAtomic(dir.root() / "learner.json", result.dump(2) + "\n");
  spdlog::info("learner done ({}): {} env steps, {} updates in {:.1f} s; held-out success {:.3f}",
               r.stop_reason, r.env_steps, r.updates, r.wall_s,
               r.final_eval.value("success_rate", 0.0));
  LingerUntilStopped(args.linger_s, g_stop);
  return kExitOk;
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
