// E environments stepped at once (EnvPool-style vectorised environment): actions [E] in,
// structure-of-arrays out: observations [E, obs_dim], rewards [E], terminal [E], truncated [E],
// so that one batched policy forward pass serves all E. It is the UAV task's wingman::VecEnv
// (common/vec_env.h), which the trainers, the evaluators and the worker loops drive.
//
// Auto-reset: an environment whose episode ends in a Step is reset in that same Step. Its row of
// obs() then holds the first observation of the new episode (what the policy acts on next), and
// its row of final_obs() holds the last observation of the finished episode (the s' of the
// transition, needed to bootstrap a truncated episode). reward/terminal/truncated describe the
// finished step. next_obs(e) gives the transition's s' for either case.
//
// Finished episodes are kept until taken, either as the contract's EpisodeEnd (TakeEnded: outcome
// code = worker::Outcome, success = goal, scenario = conflict place, flown, planned and first
// master path) or as the full EpisodeRecord (TakeFinished); both take the same episodes.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/vec_env.h"
#include "planner/random.h"
#include "worker/episode.h"
#include "worker/scenario_feed.h"
#include "worker/uav_env.h"

namespace wingman::worker {

enum class ScenarioOrder {
  kRandom,  // each env draws its scenarios with its own RNG (training)
  kCycle,   // env e flies scenarios e, e + E, e + 2E, ... (evaluation: each scenario in turn)
};

class EnvBatch final : public VecEnv {
 public:
  // Env e is seeded from seed + e. Throws std::invalid_argument for num_envs < 1 or a null set.
  EnvBatch(std::shared_ptr<const EnvScenarios> scenarios, int num_envs, uint64_t seed,
           ScenarioOrder order = ScenarioOrder::kRandom);
  // Flies the feed's windows (worker/scenario_feed.h): window 0 first, window k + 1 after every
  // feed->refresh_steps() env steps (a fixed feed: always its one set).
  EnvBatch(std::shared_ptr<ScenarioFeed> feed, int num_envs, uint64_t seed,
           ScenarioOrder order = ScenarioOrder::kRandom);

  int num_envs() const override { return static_cast<int>(envs_.size()); }
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return kNumActions; }
  // worker::Outcome's names: "none", "goal", "collision_building", ...
  std::span<const char* const> outcome_names() const override { return OutcomeNames(); }

  // Resets every environment (writes obs()).
  void Reset() override;
  // actions: [E], each in [0, 5). Throws std::invalid_argument for a wrong size,
  // std::out_of_range for a bad action.
  void Step(std::span<const int32_t> actions) override;

  const float* obs() const override { return obs_.data(); }        // [E, obs_dim]
  const float* final_obs() const { return final_obs_.data(); }     // [E, obs_dim], rows where done
  const float* reward() const override { return reward_.data(); }  // [E]
  const uint8_t* terminal() const override { return terminal_.data(); }    // [E]
  const uint8_t* truncated() const override { return truncated_.data(); }  // [E]
  // The s' of env e's last transition: final_obs row if its episode ended, else obs row.
  const float* next_obs(int e) const override {
    return (terminal_[e] | truncated_[e] ? final_obs_.data() : obs_.data()) +
           static_cast<size_t>(e) * obs_dim_;
  }

  // The episodes finished since the last TakeEnded or TakeFinished, in the order they ended.
  void TakeEnded(std::vector<EpisodeEnd>* out) override;
  // The teacher is the oracle (worker/oracle.h), which knows the masters' motion of the episode:
  // at a guided episode's first step it searches a flight to the goal and then flies it. An
  // episode it finds no flight for keeps the given actions. The draws use the batch's own RNG,
  // so the environments' own random streams are the same with and without demonstrations.
  void Guide(double fraction, std::span<int32_t> actions) override;
  int64_t guided_episodes() const { return guided_episodes_; }    // flown by the teacher
  int64_t unguided_episodes() const { return unguided_episodes_; }  // drawn, but no flight found
  std::vector<EpisodeRecord> TakeFinished();
  const OutcomeCounts& counts() const { return counts_; }
  uint64_t env_steps() const { return env_steps_; }

  const UavEnv& env(int e) const { return envs_[e]; }
  UavEnv& env(int e) { return envs_[e]; }
  const ScenarioFeed* feed() const { return feed_.get(); }
  uint64_t window() const { return window_; }  // the feed's window the envs move to

 private:
  void Refresh();
  std::shared_ptr<ScenarioFeed> feed_;
  uint64_t window_ = 0;
  uint64_t next_refresh_ = 0;  // env steps; 0: never

  std::vector<UavEnv> envs_;
  int obs_dim_;
  std::vector<float> obs_, final_obs_, reward_;
  std::vector<uint8_t> terminal_, truncated_;
  std::vector<EpisodeRecord> finished_;
  OutcomeCounts counts_;
  uint64_t env_steps_ = 0;

  struct Demonstration {
    bool active = false;
    std::vector<int> actions;  // the teacher's flight from step 0
  };
  std::vector<Demonstration> demos_;  // [E], sized by the first Guide
  planner::Rng demo_rng_;
  int64_t guided_episodes_ = 0, unguided_episodes_ = 0;
};

}  // namespace wingman::worker
