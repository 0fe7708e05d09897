// The wiring between the worker's EnvBatch and the learner's in-process trainer and evaluator
// (learner/vec_env.h), shared by `wingman train`, `wingman eval` and the learning test:
//   - WorkerVecEnv adapts worker::EnvBatch to learner::VecEnv;
//   - MakeScenarioSet builds a prepared scenario set (train, held-out starts, held-out maps);
//   - DqnTrainConfigOf picks the learner's sections out of the config tree.
#pragma once


#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/app_config.h"
#include "learner/trainer.h"
#include "learner/vec_env.h"
#include "planner/scenario_generator.h"
#include "worker/env_batch.h"

namespace wingman::app {

static_assert(static_cast<int>(worker::Outcome::kGoal) == learner::kOutcomeGoal);
static_assert(static_cast<int>(worker::Outcome::kCollisionBuilding) == 2);
static_assert(static_cast<int>(worker::Outcome::kCollisionMaster) == 3);
static_assert(static_cast<int>(worker::Outcome::kOutOfMap) == 4);
static_assert(static_cast<int>(worker::Outcome::kTimeout) == 5);
static_assert(worker::kNumOutcomes == learner::kNumOutcomes);

class WorkerVecEnv final : public learner::VecEnv {
 public:
  WorkerVecEnv(std::shared_ptr<const worker::EnvScenarios> scenarios, int num_envs, uint64_t seed,
               worker::ScenarioOrder order)
      : batch_(std::move(scenarios), num_envs, seed, order) {}

  int num_envs() const override { return batch_.num_envs(); }
  int obs_dim() const override { return batch_.obs_dim(); }
  int num_actions() const override { return worker::kNumActions; }
  void Reset() override { batch_.Reset(); }
  void Step(std::span<const int32_t> actions) override { batch_.Step(actions); }
  const float* obs() const override { return batch_.obs(); }
  const float* next_obs(int e) const override { return batch_.NextObs(e); }
  const float* reward() const override { return batch_.reward(); }
  const uint8_t* terminal() const override { return batch_.terminal(); }
  const uint8_t* truncated() const override { return batch_.truncated(); }
  // EnvBatch records the episodes of a step in environment order, so the k-th record of this
  // step belongs to the k-th environment whose episode ended.
  void TakeEnded(std::vector<learner::EpisodeEnd>* out) override {
    std::vector<worker::EpisodeRecord> records = batch_.TakeFinished();
    size_t k = 0;
    for (int e = 0; e < batch_.num_envs() && k < records.size(); ++e) {
      if (!(batch_.terminal()[e] || batch_.truncated()[e])) continue;
      const worker::EpisodeRecord& r = records[k++];
      out->push_back({e, static_cast<int>(r.outcome), r.episode_return, r.length, r.min_separation});
    }
    if (k != records.size()) {
      throw std::logic_error("WorkerVecEnv: " + std::to_string(records.size()) +
                             " finished episodes for " + std::to_string(k) + " ended environments");
    }
  }
  worker::EnvBatch& batch() { return batch_; }

 private:
  worker::EnvBatch batch_;
};

inline planner::ScenarioSet ParseScenarioSet(const std::string& name) {
  if (name == "train") return planner::ScenarioSet::kTrain;
  if (name == "held_out") return planner::ScenarioSet::kHeldOut;
  if (name == "held_out_maps") return planner::ScenarioSet::kHeldOutMaps;
  throw ConfigError("scenario set '" + name + "': use train, held_out or held_out_maps");
}

// One set of the library (train, held_out, held_out_maps); throws ConfigError when it is empty
// (e.g. scenarios.held_out = 0).
inline const std::vector<planner::Scenario>& NonEmptySet(planner::ScenarioLibrary& library,
                                                         const std::string& set) {
  const std::vector<planner::Scenario>& scenarios = library.Get(ParseScenarioSet(set));
  if (scenarios.empty()) {
    throw ConfigError("the scenario set '" + set + "' is empty (see the scenarios section)");
  }
  return scenarios;
}

// The prepared scenarios of one set of the config's scenario library (NonEmptySet).
inline std::shared_ptr<const worker::EnvScenarios> MakeScenarioSet(planner::ScenarioLibrary& library,
                                                                   const AppConfig& config,
                                                                   const std::string& set) {
  return worker::MakeEnvScenarios(NonEmptySet(library, set), config.env);
}

// A worker's training scenarios, planned by a library that is gone when this returns, without
// the raw FM² paths (only plots draw them). app/cmd_worker.cpp prepares them for its environments
// and gives the planner's freed memory back (malloc_trim), so a worker keeps only what it flies.
inline std::vector<planner::Scenario> PlanTrainingScenarios(const AppConfig& config) {
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  std::vector<planner::Scenario> scenarios = NonEmptySet(library, "train");
  for (auto& s : scenarios) s.slave_raw_path = {};  // only plots (wingman plan, reports) draw it
  return scenarios;
}

// The evaluation scenarios: config.eval.set, spread evenly (planner::EvenlySpread) to
// config.eval.episodes when that is fewer than the set holds, so that a short periodic evaluation
// covers every conflict place instead of the set's first place only.
inline std::shared_ptr<const worker::EnvScenarios> MakeEvalScenarioSet(planner::ScenarioLibrary& library,
                                                                       const AppConfig& config) {
  return worker::MakeEnvScenarios(
      planner::EvenlySpread(NonEmptySet(library, config.eval.set), config.eval.episodes), config.env);
}

// A learner process that has written its result keeps its DDS participant until `stop` (SIGTERM:
// `wingman launch` stops the workers first) or `seconds` pass. Fast DDS 2.9.1 can deadlock a
// worker whose reliable writer is blocked on a full history when the learner's reader leaves
// (StatefulWriter::matched_reader_remove against DataWriterImpl::write, a lock-order inversion
// fixed upstream later), so the learner leaves last.
inline void LingerUntilStopped(double seconds, const std::atomic<bool>& stop) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop.load(std::memory_order_relaxed) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

inline learner::DqnTrainConfig DqnTrainConfigOf(const AppConfig& config) {
  learner::DqnTrainConfig c;
  c.network = config.network;
  c.dqn = config.dqn;
  c.replay = config.replay;
  c.exploration = config.explore;
  c.train = config.train;
  c.eval = config.eval;
  return c;
}

}  // namespace wingman::app
