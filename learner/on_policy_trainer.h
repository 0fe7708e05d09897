// The in-process on-policy training loop (A2C, A3C, PPO): actors with their own environments
// produce RolloutSegments, the learner consumes them, weights go back to the actors. Only the
// wiring lives here; the maths is in a3c.h / ppo.h, acting in rollout.h. The DDS mode runs the
// same actors in workers and the same learners behind the transport.
//
//   a2c: one actor with actors * envs_per_actor environments; every segment has lag 0.
//   a3c: `actors` actors act concurrently with the weights of the round's start; their segments
//        arrive one after the other and each is applied at once, so segment k of a round has
//        lag k (IMPALA-style staleness; a3c.correction = vtrace corrects it).
//   ppo: one actor with num_envs environments; segments_per_update segments per update. Every
//        segment is acted with the current version (the loop is synchronous), so none is stale.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learner/a3c.h"
#include "learner/ppo.h"
#include "learner/rollout.h"

namespace wingman::learner {

// Makes the environments of one actor: `num_envs` of them, seeded from `seed`.
using OnPolicyEnvFactory =
    std::function<std::unique_ptr<OnPolicyEnv>(int actor, int num_envs, uint64_t seed)>;

struct OnPolicySummary {
  uint64_t env_steps = 0;
  uint64_t updates = 0;
  uint64_t segments = 0;
  uint64_t stale = 0;     // PPO: segments of an older policy version, dropped
  uint64_t rejected = 0;  // malformed segments
  uint64_t episodes = 0;
  double mean_lag = 0;    // mean over the applied segments
  uint64_t max_lag = 0;
};

class OnPolicyTrainer {
 public:
  // algo: a2c | a3c | ppo (throws std::invalid_argument otherwise).
  OnPolicyTrainer(const std::string& algo, const A3cOptions& a3c, const PpoOptions& ppo,
                  const OnPolicyEnvFactory& make_env, uint64_t seed);
  ~OnPolicyTrainer();

  // Trains until `env_steps` more environment steps were taken. Every `metrics_every` updates,
  // one JSON object of metrics is handed to on_metrics (if set).
  void Train(uint64_t env_steps, int metrics_every,
             const std::function<void(const nlohmann::json&)>& on_metrics);

  const nn::ActorCritic& policy() const;
  const nn::ActorCriticSpec& spec() const { return spec_; }
  const std::string& algo() const { return algo_; }
  const OnPolicySummary& summary() const { return summary_; }

 private:
  struct Actor;
  struct Window;
  void TrainPpo(uint64_t until, int metrics_every,
                const std::function<void(const nlohmann::json&)>& on_metrics);
  void TrainA3c(uint64_t until, int metrics_every,
                const std::function<void(const nlohmann::json&)>& on_metrics);
  void CountEpisodes(const RolloutSegment& seg, Actor& actor);

  std::string algo_;
  A3cOptions a3c_options_;
  PpoOptions ppo_options_;
  nn::ActorCriticSpec spec_;
  std::unique_ptr<A3cLearner> a3c_;
  std::unique_ptr<PpoLearner> ppo_;
  std::vector<std::unique_ptr<Actor>> actors_;
  OnPolicySummary summary_;
  double lag_sum_ = 0;
  double return_sum_ = 0;  // episode returns since the last metrics row
  uint64_t returns_counted_ = 0;
};

}  // namespace wingman::learner
