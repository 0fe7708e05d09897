// The learner process of the DQN family (Ape-X learner): the workers' transition batches go into
// its replay buffer, the learner service trains QLearner from it (transport/learner_process.h).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "learner/best_checkpoint.h"
#include "learner/evaluation.h"
#include "learner/learner_state.h"
#include "learner/nn/checkpoint.h"
#include "learner/q_learning.h"
#include "learner/replay.h"
#include "learner/trainer.h"
#include "transport/learner_process.h"
#include "transport/learner_resume.h"
#include "transport/learner_service.h"

namespace wingman::transport {
namespace {

namespace fs = std::filesystem;

// The learning core's objects (QLearner, ReplayBuffer) behind the learner service's Trainer.
class DqnTrainer final : public Trainer {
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
  learner::StateFile SaveState(const LearnerCounters& c, const std::string& run_id) {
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

}  // namespace

int RunDqnLearnerProcess(const LearnerProcess& p) {
  const AppConfig& config = p.config;
  const RunDir& dir = p.dir;
  VecEnv& eval_env = p.eval_env;
  const auto spec =
      learner::nn::NetworkSpec::From(config.network, eval_env.obs_dim(), eval_env.num_actions());
  DqnTrainer trainer(config, spec);
  std::string run_id = p.run_id;
  Resumed resumed;
  if (p.resume) {
    resumed = ResumeTrainer(dir, config.checkpoint, config.launch.weights_every, &run_id,
                            [&](const learner::StateFile& f, const nlohmann::json& meta,
                                uint64_t) { return trainer.RestoreState(f, meta); });
    p.metrics.Write(resumed.record);
  }
  learner::GreedyQPolicy eval_policy(trainer.spec());  // not `spec`: dueling has its own head
  learner::BestCheckpoint best(dir.checkpoints_dir());
  Evaluator evaluate = [&](const std::vector<float>& params) {
    eval_policy.net().SetParameters(params);
    nlohmann::json j = learner::Evaluate(eval_policy, eval_env, config.eval.episodes).ToJson();
    j["set"] = config.eval.set;
    best.Offer(j.value("success_rate", 0.0), [&](const fs::path& f) {
      learner::nn::SaveCheckpoint(f, eval_policy.net(),
                                  nlohmann::json{{"chosen_by", config.eval.set}}.dump());
    });
    return j;
  };

  auto transport = p.make_transport(
      run_id, TransitionSpec{static_cast<uint32_t>(spec.obs_dim),
                             static_cast<uint32_t>(spec.num_actions), 4096});
  spdlog::info("learner {} (run {}): {} on {}, {} {} scenarios for evaluation, replay {} MB",
               dir.root().string(), run_id, config.train.algo, spec.ToString(),
               p.eval_scenarios, config.eval.set, trainer.replay_memory_bytes() >> 20);

  LearnerServiceOptions o = ServiceOptionsOf(p, run_id);
  o.weights_every = config.launch.weights_every;
  o.replay_ratio = config.train.replay_ratio;
  // train.checkpoint_every is in env steps; at replay_ratio updates per step that many updates.
  o.checkpoint_every =
      config.train.checkpoint_every > 0
          ? std::max<uint64_t>(1, config.train.checkpoint_every * config.train.replay_ratio)
          : 0;
  SetStateCheckpoints(dir, config.checkpoint, resumed, &o, [&](const LearnerCounters& c) {
    return trainer.SaveState(c, run_id);
  });
  const LearnerServiceResult r =
      RunLearnerService(o, &trainer, *transport, evaluate, RecordAndLog(p), p.stop);
  const nlohmann::json result = LearnerResultJson(config, r, *transport);
  WriteFileAtomic(dir.root() / "learner.json", result.dump(2) + "\n");
  spdlog::info("learner done ({}): {} env steps, {} updates in {:.1f} s; held-out success {:.3f}",
               r.stop_reason, r.env_steps, r.updates, r.wall_s,
               r.final_eval.value("success_rate", 0.0));
  LingerUntilStopped(p.linger_s, p.stop);
  return 0;
}

}  // namespace wingman::transport
