// The on-policy family (A3C, A2C, PPO) over the transport: the learning core's pieces behind the
// transport's SegmentActor / SegmentTrainer (transport/actor_learner.h), used by `wingman worker`
// and `wingman learner` when train.algo is a2c, a3c or ppo. The maths stays in learner/a3c.h,
// learner/ppo.h and learner/rollout.h; only the wiring is here.
//
// Versions on the wire start at 1 (a worker takes weights newer than the ones it has, 0 = none),
// so wire version = learner version + 1; segments carry the wire version they were acted with.
//   a3c: every segment is applied as it arrives (A3cLearner::Update), lag recorded;
//   a2c: the learner gathers one segment of the current version from each of the launch.workers
//        workers, concatenates them along the environment axis and applies one synchronous
//        A3cLearner::Update (lag 0);
//   ppo: each worker acts ceil(ppo.segments_per_update / launch.workers) segments per version,
//        then waits; all of them, of the current version, form the batch (PpoOverWorkers;
//        PpoLearner::Add counts the stale ones).
#pragma once

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/app_config.h"
#include "app/learner_env.h"
#include "app/learner_resume.h"
#include "app/train_on_policy.h"
#include "launch/learner_cpus_dds.h"
#include "learner/a3c.h"
#include "learner/best_checkpoint.h"
#include "learner/learner_state.h"
#include "learner/nn/checkpoint.h"
#include "learner/ppo.h"
#include "learner/rollout.h"
#include "transport/actor_learner.h"
#include "transport/segment_service.h"
#include "transport/transport_dds.h"
#include "transport/worker_loop.h"

namespace wingman::app {

// Segments of one version per worker the algorithm asks for (0: no limit, A3C).
inline uint32_t SegmentsPerVersion(const AppConfig& config) {
  if (config.train.algo == "a2c") return 1;
  if (config.train.algo == "ppo") {
    const uint32_t n = std::max<uint32_t>(1, config.launch.workers);
    return (static_cast<uint32_t>(config.ppo.segments_per_update) + n - 1) / n;
  }
  return 0;
}

// PPO over W workers: each acts SegmentsPerVersion segments of a version, so the batch is all of
// them, W * ceil(ppo.segments_per_update / W) (ppo.segments_per_update when W divides it). A
// batch of exactly segments_per_update would leave the rest of every round acted and unused.
inline learner::PpoOptions PpoOverWorkers(const AppConfig& config) {
  learner::PpoOptions o = config.ppo;
  o.segments_per_update =
      static_cast<int>(SegmentsPerVersion(config) * std::max<uint32_t>(1, config.launch.workers));
  return o;
}

inline int RolloutStepsOf(const AppConfig& config) {
  return config.train.algo == "ppo" ? config.ppo.rollout_steps : config.a3c.rollout_steps;
}

// learner::OnPolicyActor on its environments (a worker's EnvBatch) as the worker loop's
// SegmentActor.
class OnPolicySegmentActor final : public transport::SegmentActor {
 public:
  OnPolicySegmentActor(const learner::nn::ActorCriticSpec& spec, VecEnv* env, uint64_t seed,
                       uint32_t worker_id)
      : env_(env), actor_(spec, env, seed, worker_id), arch_(spec.ToString()) {}
  bool Load(const WeightsMessage& w, std::string* why) override {
    const size_t want = actor_.network().parameters().size();
    if (w.architecture != arch_ || w.params.size() != want) {
      *why = "weights of '" + w.architecture + "' (" + std::to_string(w.params.size()) +
             " parameters), this worker runs '" + arch_ + "' (" + std::to_string(want) + ")";
      return false;
    }
    actor_.SetWeights(w.params, w.version);
    return true;
  }
  void Collect(int steps, RolloutSegment* segment, std::vector<EpisodeEnd>* ended) override {
    actor_.Collect(steps, segment, ended);
  }
  std::span<const char* const> outcome_names() const override { return env_->outcome_names(); }

 private:
  VecEnv* env_;
  learner::OnPolicyActor actor_;
  std::string arch_;
};

// Concatenates segments of equal T along the environment axis ([T, E] arrays: per step t the
// environments of segment 0, then of segment 1, ...).                                 -> *out
inline void ConcatenateSegments(const std::vector<RolloutSegment>& parts, RolloutSegment* out) {
  const RolloutSegment& first = parts.front();
  const size_t T = first.steps, D = first.obs_dim;
  uint32_t E = 0;
  for (const auto& p : parts) E += p.envs;
  *out = RolloutSegment{};
  out->run_id = first.run_id;
  out->policy_version = first.policy_version;
  out->obs_dim = first.obs_dim;
  out->steps = first.steps;
  out->envs = E;
  auto append = [](std::vector<float>& dst, const std::vector<float>& src, size_t at, size_t n) {
    dst.insert(dst.end(), src.begin() + at, src.begin() + at + n);
  };
  for (size_t t = 0; t < T; ++t) {
    for (const auto& p : parts) {
      const size_t e0 = t * p.envs, n = p.envs;
      append(out->obs, p.obs, e0 * D, n * D);  // [T, E, D]
      out->actions.insert(out->actions.end(), p.actions.begin() + e0, p.actions.begin() + e0 + n);
      append(out->rewards, p.rewards, e0, n);
      out->terminal.insert(out->terminal.end(), p.terminal.begin() + e0,
                           p.terminal.begin() + e0 + n);
      out->truncated.insert(out->truncated.end(), p.truncated.begin() + e0,
                            p.truncated.begin() + e0 + n);
      append(out->behaviour_logp, p.behaviour_logp, e0, n);
      append(out->values, p.values, e0, n);
    }
  }
  for (const auto& p : parts) {
    append(out->bootstrap_obs, p.bootstrap_obs, 0, p.bootstrap_obs.size());  // [E, D]
    append(out->initial_state, p.initial_state, 0, p.initial_state.size());  // [E, S]
  }
}

// A3cLearner / PpoLearner as the learner service's SegmentTrainer.
class OnPolicySegmentTrainer final : public transport::SegmentTrainer {
 public:
  OnPolicySegmentTrainer(const AppConfig& config, const learner::nn::ActorCriticSpec& spec)
      : config_(config), algo_(config.train.algo), gather_(std::max<uint32_t>(1, config.launch.workers)) {
    if (algo_ == "ppo") {
      ppo_ = std::make_unique<learner::PpoLearner>(PpoOverWorkers(config), spec, config.seed);
    } else {
      a3c_ = std::make_unique<learner::A3cLearner>(config.a3c, spec, config.seed);
    }
  }

  transport::SegmentUse Consume(const RolloutSegment& wire) override {
    // Acted with the weights of the learner's life before a resume: their version numbers are
    // not this learner's, so none is used (counted as stale).
    if (wire.policy_version < first_version_) return transport::SegmentUse::kStale;
    RolloutSegment seg = wire;
    seg.policy_version = wire.policy_version > 0 ? wire.policy_version - 1 : 0;
    if (!learner::CheckSegment(seg, net().spec()).empty()) {
      ++rejected_;
      return transport::SegmentUse::kRejected;
    }
    if (algo_ == "ppo") {
      const uint64_t stale = ppo_->stale();
      if (ppo_->Add(seg)) return transport::SegmentUse::kQueued;
      return ppo_->stale() > stale ? transport::SegmentUse::kStale
                                   : transport::SegmentUse::kRejected;
    }
    if (algo_ == "a2c") {  // synchronous: only the current version, one segment per worker
      if (seg.policy_version != a3c_->version()) return transport::SegmentUse::kStale;
      if (!pending_.empty() && seg.steps != pending_.front().steps) {
        ++rejected_;
        return transport::SegmentUse::kRejected;
      }
      pending_.push_back(std::move(seg));
      return transport::SegmentUse::kQueued;
    }
    Record(a3c_->Update(seg));  // a3c: at once, with the newest weights
    return transport::SegmentUse::kApplied;
  }
  bool BatchReady() const override {
    return algo_ == "ppo" ? ppo_->Ready() : algo_ == "a2c" && pending_.size() >= gather_;
  }
  void UpdateBatch() override {
    if (algo_ == "ppo") {
      const learner::PpoMetrics m = ppo_->Update();
      window_.Add(m.loss, m.explained_variance, m.grad_norm, 0);
      return;
    }
    RolloutSegment merged;
    ConcatenateSegments(pending_, &merged);
    pending_.clear();
    Record(a3c_->Update(merged));
  }
  void SetProgress(double done) override {
    if (ppo_) ppo_->SetProgress(done);
    if (a3c_) a3c_->SetProgress(done);
  }
  uint64_t version() const override {
    return (algo_ == "ppo" ? ppo_->version() : a3c_->version()) + 1;
  }
  std::vector<float> Params() const override {
    const auto p = net().parameters();
    return {p.begin(), p.end()};
  }
  std::string Architecture() const override { return net().spec().ToString(); }
  std::vector<std::pair<std::string, double>> TakeMetrics() override {
    const double inv = window_.n ? 1.0 / window_.n : 0.0;
    std::vector<std::pair<std::string, double>> out = {
        {"policy_loss", window_.pg * inv},
        {"value_loss", window_.vl * inv},
        {"entropy", window_.ent * inv},
        {"approx_kl", window_.kl * inv},
        {"explained_variance", window_.ev * inv},
        {"grad_norm", window_.grad * inv},
        {"lag", window_.lag * inv},
        {"window_updates", static_cast<double>(window_.n)},
        {"rejected_segments", static_cast<double>(rejected_ + (ppo_ ? ppo_->rejected()
                                                                     : a3c_->rejected()))},
        {"stale_segments", static_cast<double>(ppo_ ? ppo_->stale() : 0)}};
    // A3C/A2C: mean pi/mu of the applied segments' actions (1 on-policy; V-trace clips it).
    if (!ppo_ && window_.n) out.push_back({"mean_rho", window_.rho * inv});
    window_ = Window{};
    return out;
  }
  std::string Checkpoint(const std::string& dir, uint64_t updates) override {
    namespace fs = std::filesystem;
    learner::TrainProgress p;
    p.updates = static_cast<int64_t>(updates);
    const std::string meta = OnPolicyCheckpointMetadata(config_, p);
    const fs::path file = fs::path(dir) / ("update-" + std::to_string(updates) + ".wnet");
    learner::nn::SaveCheckpoint(file, net(), meta);
    learner::nn::SaveCheckpoint(fs::path(dir) / "final.wnet", net(), meta);
    return file.string();
  }

  // The full training state (learner/learner_state.h) with the service's counters (and the run
  // id) in section "meta", as the DQN learner writes it. A2C's and PPO's partial batch is not
  // saved: a resumed learner gathers a new one.
  learner::StateFile SaveState(const transport::LearnerCounters& c, const std::string& run_id) {
    learner::StateFile file;
    file.Put("meta", nlohmann::json{{"run_id", run_id},
                                    {"algo", algo_},
                                    {"env_steps", c.env_steps},
                                    {"updates", c.updates},
                                    {"version", c.version},
                                    {"episodes", c.episodes},
                                    {"wall_s", c.wall_s},
                                    {"received", c.env_steps},
                                    {"seed", config_.seed},
                                    {"rejected_segments", rejected_}}
                         .dump());
    if (ppo_) {
      learner::PutPpoLearner(*ppo_, &file);
    } else {
      learner::PutA3cLearner(*a3c_, &file);
    }
    return file;
  }
  // Restores what SaveState wrote and continues at wire version `version` (above every version
  // the workers may hold, so that they take the resumed weights at once). Returns false: there
  // is no replay buffer to restore.
  bool RestoreState(const learner::StateFile& file, const nlohmann::json& meta, uint64_t version) {
    if (meta.value("algo", "") != algo_) {
      throw learner::nn::CheckpointError("checkpoint '" + file.source() + "' is of algorithm '" +
                                         meta.value("algo", "") + "', this run trains '" + algo_ +
                                         "'");
    }
    if (ppo_) {
      learner::RestorePpoLearner(file, ppo_.get());
      ppo_->SetCounters(version - 1, ppo_->stale(), ppo_->rejected(), ppo_->max_stale_lag());
    } else {
      learner::RestoreA3cLearner(file, a3c_.get());
      a3c_->SetCounters(version - 1, a3c_->rejected());
    }
    rejected_ = meta.value("rejected_segments", uint64_t{0});
    first_version_ = version;
    pending_.clear();
    return false;
  }

 private:
  struct Window {
    int n = 0;
    double pg = 0, vl = 0, ent = 0, kl = 0, ev = 0, grad = 0, lag = 0, rho = 0;
    void Add(const learner::PolicyLossTerms& t, float explained, float grad_norm, double seg_lag) {
      ++n;
      pg += t.policy_loss;
      vl += t.value_loss;
      ent += t.entropy;
      kl += t.approx_kl;
      ev += explained;
      grad += grad_norm;
      lag += seg_lag;
    }
  };
  void Record(const learner::A3cMetrics& m) {
    if (!m.accepted) {
      ++rejected_;
      return;
    }
    window_.Add(m.loss, m.explained_variance, m.grad_norm, static_cast<double>(m.lag));
    window_.rho += m.mean_rho;
  }
  const learner::nn::ActorCritic& net() const {
    return ppo_ ? ppo_->network() : a3c_->network();
  }

  const AppConfig& config_;
  const std::string algo_;
  const size_t gather_;
  std::unique_ptr<learner::PpoLearner> ppo_;
  std::unique_ptr<learner::A3cLearner> a3c_;
  std::vector<RolloutSegment> pending_;  // a2c: the current version's segments
  uint64_t rejected_ = 0;
  uint64_t first_version_ = 0;  // wire version this learner (or its resumed life) started at
  Window window_;
};

// The learner process of the on-policy family (called by `wingman learner` with the run folder
// prepared): trains from the workers' segments, evaluates the greedy policy on the held-out
// starts, writes learner.json as the DQN learner does (plus "segments").
inline int RunOnPolicyLearnerProcess(const AppConfig& config, const RunDir& dir,
                                     std::string run_id, bool resume, JsonlWriter& metrics,
                                     const std::function<void(const nlohmann::json&)>& log,
                                     const std::atomic<bool>& stop, double linger_s = 0) {
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  auto eval_set = MakeEvalScenarioSet(library, config);
  const int eval_envs = static_cast<int>(std::min<int64_t>(config.eval.envs, config.eval.episodes));
  worker::EnvBatch eval_env(eval_set, eval_envs, config.seed + 1000003,
                            worker::ScenarioOrder::kCycle);
  const learner::nn::ActorCriticSpec spec = learner::OnPolicySpec(
      OnPolicyConfigOf(config), eval_set->obs_dim(), worker::kNumActions);
  OnPolicySegmentTrainer trainer(config, spec);
  Resumed resumed;
  if (resume) {  // every update publishes a version
    resumed = ResumeTrainer(dir, config, 1, &run_id,
                            [&](const learner::StateFile& f, const nlohmann::json& meta,
                                uint64_t version) { return trainer.RestoreState(f, meta, version); });
    metrics.Write(resumed.record);
  }
  learner::nn::ActorCritic eval_net(spec);
  learner::BestCheckpoint best(dir.checkpoints_dir());
  transport::Evaluator evaluate = [&](const std::vector<float>& params) {
    eval_net.SetParameters(params);
    nlohmann::json j = learner::EvaluatePolicy(eval_net, eval_env, config.eval.episodes).ToJson();
    j["set"] = config.eval.set;
    best.Offer(j.value("success_rate", 0.0), [&](const std::filesystem::path& f) {
      learner::nn::SaveCheckpoint(f, eval_net, nlohmann::json{{"chosen_by", config.eval.set}}.dump());
    });
    return j;
  };
  transport::TransitionSpec tspec{static_cast<uint32_t>(spec.obs_dim),
                                  static_cast<uint32_t>(spec.num_actions), 4096};
  auto transport = launch::MakeLearnerTransportOffTrainingCpus(
      config.transport, config.launch.learner_cpus, run_id, tspec);
  spdlog::info("learner {} (run {}): {} on {}, {} segments of {} steps per version per worker "
               "(0: no limit), {} {} scenarios for evaluation",
               dir.root().string(), run_id, config.train.algo, spec.ToString(),
               SegmentsPerVersion(config), RolloutStepsOf(config), eval_set->size(),
               config.eval.set);
  transport::LearnerServiceOptions o;
  o.run_id = run_id;
  o.max_env_steps = static_cast<uint64_t>(config.train.budget);
  o.max_seconds = config.launch.max_seconds;
  o.metrics_period_s = config.launch.metrics_period_s;
  o.eval_period_s = config.launch.eval_period_s;
  o.target_success = config.launch.target_success;
  o.checkpoint_dir = dir.checkpoints_dir().string();
  SetStateCheckpoints(dir, config, resumed, &o, [&](const transport::LearnerCounters& c) {
    return trainer.SaveState(c, run_id);
  });
  const transport::SegmentServiceResult sr = transport::RunSegmentLearnerService(
      o, &trainer, *transport, evaluate,
      [&](const nlohmann::json& rec) {
        metrics.Write(rec);
        log(rec);
      },
      stop);
  const transport::LearnerServiceResult& r = sr.service;
  const nlohmann::json result = {
      {"algo", config.train.algo},    {"env_steps", r.env_steps},
      {"updates", r.updates},         {"version", r.version},
      {"episodes", r.episodes},       {"wall_s", r.wall_s},
      {"stop_reason", r.stop_reason}, {"time_to_success_s", r.time_to_success},
      {"final_eval", r.final_eval},   {"segments", sr.ToJson()},
      {"transport", transport::InboxJson(transport->inbox())}};
  WriteFileAtomic(dir.root() / "learner.json", result.dump(2) + "\n");
  spdlog::info("learner done ({}): {} env steps, {} updates, {} segments ({} stale, mean lag "
               "{:.2f}) in {:.1f} s; held-out success {:.3f}",
               r.stop_reason, r.env_steps, r.updates, sr.segments, sr.stale, sr.mean_lag,
               r.wall_s, r.final_eval.value("success_rate", 0.0));
  LingerUntilStopped(linger_s, stop);
  return 0;
}

// The worker process of the on-policy family: OnPolicyActor on its own EnvBatch (env e of worker
// I seeded from seed + 1000 (I + 1) as the DQN workers) of the training scenarios `train_set`,
// whole segments over DDS. `t0`: when the worker started (it logs its start-up time).
inline int RunOnPolicyWorkerProcess(const AppConfig& config, uint32_t id,
                                    const std::string& run_id,
                                    std::shared_ptr<worker::ScenarioFeed> train_set,
                                    std::chrono::steady_clock::time_point t0,
                                    const std::atomic<bool>& stop) {
  const int E = static_cast<int>(config.launch.envs_per_worker);
  worker::EnvBatch env(train_set, E, config.seed + 1000 * (uint64_t{id} + 1));
  const learner::nn::ActorCriticSpec spec =
      learner::OnPolicySpec(OnPolicyConfigOf(config), env.obs_dim(), env.num_actions());
  OnPolicySegmentActor actor(spec, &env, config.seed + 7919 * (uint64_t{id} + 1), id);
  transport::SegmentLoopOptions o;
  o.worker_id = id;
  o.incarnation = static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch() /
                                        std::chrono::nanoseconds(1));
  o.run_id = run_id;
  o.rollout_steps = RolloutStepsOf(config);
  o.segments_per_version = SegmentsPerVersion(config);
  o.heartbeat_s = config.transport.heartbeat_s;
  o.path_points = config.launch.path_points;
  auto transport = transport::MakeDdsWorkerTransport(config.transport, run_id);
  spdlog::info("worker {} (pid {}): {} {} training scenarios, {} envs, segments of {} steps, {} "
               "per version (0: no limit), ready in {:.1f} s",
               id, ::getpid(), config.train.algo, train_set->Window(0)->size(), E, o.rollout_steps,
               o.segments_per_version,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const transport::WorkerLoopStats s = transport::RunSegmentWorkerLoop(o, actor, *transport, stop);
  spdlog::info("worker {} done: {} env steps, {} episodes, {} segments, {} retries, {} failures, "
               "{} weights loaded ({} rejected), policy version {}, waited {} times ({:.1f} s) "
               "for a new version",
               id, s.env_steps, s.episodes, s.segments_sent, s.publish_retries, s.publish_failures,
               s.weights_loaded, s.weights_rejected, s.policy_version, s.version_waits,
               s.version_wait_s);
  LogFeed(id, *train_set);
  return 0;
}

}  // namespace wingman::app
