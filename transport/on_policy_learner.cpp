// The learner side of the on-policy family (A3C, A2C, PPO) over the transport: A3cLearner /
// PpoLearner behind the segment service's SegmentTrainer (transport/actor_learner.h) and the
// learner process around it (transport/learner_process.h). The maths stays in learner/a3c.h,
// learner/ppo.h and learner/rollout.h; only the wiring is here.
//
// Wire version = learner version + 1 (transport/on_policy_actor.h).
//   a3c: every segment is applied as it arrives (A3cLearner::Update), lag recorded;
//   a2c: the learner gathers one segment of the current version from each of the launch.workers
//        workers, concatenates them along the environment axis and applies one synchronous
//        A3cLearner::Update (lag 0);
//   ppo: each worker acts ceil(ppo.segments_per_update / launch.workers) segments per version,
//        then waits; all of them, of the current version, form the batch (PpoOverWorkers;
//        PpoLearner::Add counts the stale ones).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "learner/a3c.h"
#include "learner/best_checkpoint.h"
#include "learner/evaluation.h"
#include "learner/learner_state.h"
#include "learner/nn/checkpoint.h"
#include "learner/on_policy_metrics.h"
#include "learner/ppo.h"
#include "learner/rollout.h"
#include "learner/train_config.h"
#include "transport/actor_learner.h"
#include "transport/learner_process.h"
#include "transport/learner_resume.h"
#include "transport/on_policy_actor.h"
#include "transport/segment_service.h"

namespace wingman::transport {
namespace {

// PPO over W workers: each acts SegmentsPerVersion segments of a version, so the batch is all of
// them, W * ceil(ppo.segments_per_update / W) (ppo.segments_per_update when W divides it). A
// batch of exactly segments_per_update would leave the rest of every round acted and unused.
learner::PpoOptions PpoOverWorkers(const AppConfig& config) {
  learner::PpoOptions o = config.ppo;
  o.segments_per_update =
      static_cast<int>(SegmentsPerVersion(config) * std::max<uint32_t>(1, config.launch.workers));
  return o;
}

// Concatenates segments of equal T along the environment axis ([T, E] arrays: per step t the
// environments of segment 0, then of segment 1, ...).                                 -> *out
void ConcatenateSegments(const std::vector<RolloutSegment>& parts, RolloutSegment* out) {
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
class OnPolicySegmentTrainer final : public SegmentTrainer {
 public:
  OnPolicySegmentTrainer(const AppConfig& config, const learner::nn::ActorCriticSpec& spec)
      : config_(config), algo_(config.train.algo), gather_(std::max<uint32_t>(1, config.launch.workers)) {
    if (algo_ == "ppo") {
      ppo_ = std::make_unique<learner::PpoLearner>(PpoOverWorkers(config), spec, config.seed);
    } else {
      a3c_ = std::make_unique<learner::A3cLearner>(config.a3c, spec, config.seed);
    }
  }

  SegmentUse Consume(const RolloutSegment& wire) override {
    // Acted with the weights of the learner's life before a resume: their version numbers are
    // not this learner's, so none is used (counted as stale).
    if (wire.policy_version < first_version_) return SegmentUse::kStale;
    RolloutSegment seg = wire;
    seg.policy_version = wire.policy_version > 0 ? wire.policy_version - 1 : 0;
    if (!learner::CheckSegment(seg, net().spec()).empty()) {
      ++rejected_;
      return SegmentUse::kRejected;
    }
    if (algo_ == "ppo") {
      const uint64_t stale = ppo_->stale();
      if (ppo_->Add(seg)) return SegmentUse::kQueued;
      return ppo_->stale() > stale ? SegmentUse::kStale
                                   : SegmentUse::kRejected;
    }
    if (algo_ == "a2c") {  // synchronous: only the current version, one segment per worker
      if (seg.policy_version != a3c_->version()) return SegmentUse::kStale;
      if (!pending_.empty() && seg.steps != pending_.front().steps) {
        ++rejected_;
        return SegmentUse::kRejected;
      }
      pending_.push_back(std::move(seg));
      return SegmentUse::kQueued;
    }
    Record(a3c_->Update(seg));  // a3c: at once, with the newest weights
    return SegmentUse::kApplied;
  }
  bool BatchReady() const override {
    return algo_ == "ppo" ? ppo_->Ready() : algo_ == "a2c" && pending_.size() >= gather_;
  }
  void UpdateBatch() override {
    if (algo_ == "ppo") {
      window_.Add(ppo_->Update());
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
    std::vector<std::pair<std::string, double>> out = window_.Means(/*clip_fraction=*/false);
    out.insert(out.end(),
               {{"window_updates", static_cast<double>(window_.updates())},
                {"rejected_segments",
                 static_cast<double>(rejected_ + (ppo_ ? ppo_->rejected() : a3c_->rejected()))},
                {"stale_segments", static_cast<double>(ppo_ ? ppo_->stale() : 0)}});
    // A3C/A2C: mean pi/mu of the applied segments' actions (1 on-policy; V-trace clips it).
    if (!ppo_ && window_.updates()) out.push_back({"mean_rho", window_.mean_rho()});
    window_.Clear();
    return out;
  }
  std::string Checkpoint(const std::string& dir, uint64_t updates) override {
    namespace fs = std::filesystem;
    learner::TrainProgress p;
    p.updates = static_cast<int64_t>(updates);
    const std::string meta = learner::OnPolicyCheckpointMetadata(config_, p);
    const fs::path file = fs::path(dir) / ("update-" + std::to_string(updates) + ".wnet");
    learner::nn::SaveCheckpoint(file, net(), meta);
    learner::nn::SaveCheckpoint(fs::path(dir) / "final.wnet", net(), meta);
    return file.string();
  }

  // The full training state (learner/learner_state.h) with the service's counters (and the run
  // id) in section "meta", as the DQN learner writes it. A2C's and PPO's partial batch is not
  // saved: a resumed learner gathers a new one.
  learner::StateFile SaveState(const LearnerCounters& c, const std::string& run_id) {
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
  void Record(const learner::A3cMetrics& m) {
    if (!m.accepted) {
      ++rejected_;
      return;
    }
    window_.Add(m);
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
  learner::OnPolicyMetricsWindow window_;
};

}  // namespace

int RunOnPolicyLearnerProcess(const LearnerProcess& p) {
  const AppConfig& config = p.config;
  const RunDir& dir = p.dir;
  std::string run_id = p.run_id;
  VecEnv& eval_env = p.eval_env;
  const learner::nn::ActorCriticSpec spec = learner::OnPolicySpec(
      learner::OnPolicyConfigOf(config), eval_env.obs_dim(), eval_env.num_actions());
  OnPolicySegmentTrainer trainer(config, spec);
  Resumed resumed;
  if (p.resume) {  // every update publishes a version
    resumed = ResumeTrainer(dir, config.checkpoint, 1, &run_id,
                            [&](const learner::StateFile& f, const nlohmann::json& meta,
                                uint64_t version) { return trainer.RestoreState(f, meta, version); });
    p.metrics.Write(resumed.record);
  }
  learner::nn::ActorCritic eval_net(spec);
  learner::BestCheckpoint best(dir.checkpoints_dir());
  Evaluator evaluate = [&](const std::vector<float>& params) {
    eval_net.SetParameters(params);
    learner::GreedyActorCriticPolicy greedy(eval_net, eval_env.num_envs());
    nlohmann::json j = learner::Evaluate(greedy, eval_env, config.eval.episodes).ToJson();
    j["set"] = config.eval.set;
    best.Offer(j.value("success_rate", 0.0), [&](const std::filesystem::path& f) {
      learner::nn::SaveCheckpoint(f, eval_net, nlohmann::json{{"chosen_by", config.eval.set}}.dump());
    });
    return j;
  };
  TransitionSpec tspec{static_cast<uint32_t>(spec.obs_dim), static_cast<uint32_t>(spec.num_actions),
                       4096};
  auto transport = p.make_transport(run_id, tspec);
  spdlog::info("learner {} (run {}): {} on {}, {} segments of {} steps per version per worker "
               "(0: no limit), {} {} scenarios for evaluation",
               dir.root().string(), run_id, config.train.algo, spec.ToString(),
               SegmentsPerVersion(config), RolloutStepsOf(config), p.eval_scenarios,
               config.eval.set);
  LearnerServiceOptions o = ServiceOptionsOf(p, run_id);
  SetStateCheckpoints(dir, config.checkpoint, resumed, &o, [&](const LearnerCounters& c) {
    return trainer.SaveState(c, run_id);
  });
  const SegmentServiceResult sr =
      RunSegmentLearnerService(o, &trainer, *transport, evaluate, RecordAndLog(p), p.stop);
  const LearnerServiceResult& r = sr.service;
  nlohmann::json result = LearnerResultJson(config, r, *transport);
  result["segments"] = sr.ToJson();
  WriteFileAtomic(dir.root() / "learner.json", result.dump(2) + "\n");
  spdlog::info("learner done ({}): {} env steps, {} updates, {} segments ({} stale, mean lag "
               "{:.2f}) in {:.1f} s; held-out success {:.3f}",
               r.stop_reason, r.env_steps, r.updates, sr.segments, sr.stale, sr.mean_lag,
               r.wall_s, r.final_eval.value("success_rate", 0.0));
  LingerUntilStopped(p.linger_s, p.stop);
  return 0;
}

}  // namespace wingman::transport
