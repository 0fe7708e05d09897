// The in-process on-policy training loop (`wingman train --algo a2c|a3c|ppo --transport
// inproc`): actors with their own environments produce RolloutSegments, the learner consumes
// them, weights go back to the actors. Only the wiring lives here; the maths is in a3c.h /
// ppo.h, acting in rollout.h. The DDS mode runs the same actors in workers and the same learners
// behind the transport. Options, progress and hooks are the DQN trainer's (trainer.h) and
// evaluations learner/evaluation.h's, so both families write the same run folder.
//
//   a2c: one actor with train.envs environments; every segment has lag 0.
//   a3c: a3c.actors actors with train.envs / a3c.actors environments each act concurrently with
//        the weights of the round's start; their segments arrive one after the other and each
//        is applied at once, so segment k of a round has lag k (a3c.correction = vtrace
//        corrects the off-policy gap).
//   ppo: one actor with train.envs environments; ppo.segments_per_update segments per update.
//        The loop is synchronous, so no segment is stale here (the learner still checks).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "learner/a3c.h"
#include "learner/ppo.h"
#include "learner/rollout.h"
#include "learner/trainer.h"

namespace wingman::learner {

struct OnPolicyConfig {
  std::string algo = "ppo";  // a2c | a3c | ppo
  A3cOptions a3c;
  PpoOptions ppo;
  TrainOptions train;  // budget, envs, checkpoint/eval/progress cadence (train.algo is unused)
  EvalOptions eval;
};

// Makes the environments of actor `actor`: `num_envs` of them, seeded from `seed`.
using VecEnvFactory =
    std::function<std::unique_ptr<VecEnv>(int actor, int num_envs, uint64_t seed)>;

struct OnPolicyHooks {
  std::function<void(const nlohmann::json&)> metrics;  // learner metrics rows
  std::function<void(const TrainProgress&)> progress;
  std::function<void(const nn::ActorCritic&, const TrainProgress&)> checkpoint;
  std::function<void(const EvalResult&, const TrainProgress&)> evaluated;
};

struct OnPolicyResult {
  std::unique_ptr<nn::ActorCritic> policy;
  TrainProgress progress;
  OutcomeTally outcomes;  // training episodes
  uint64_t segments = 0;
  uint64_t stale_segments = 0;     // PPO: acted with an older version, counted and dropped
  uint64_t rejected_segments = 0;  // malformed
  double mean_lag = 0;             // over the applied segments
  uint64_t max_lag = 0;
};

// The architecture the config asks for on an environment of obs_dim / num_actions.
nn::ActorCriticSpec OnPolicySpec(const OnPolicyConfig& config, int obs_dim, int num_actions);

// Trains for config.train.budget environment steps. eval_env (may be null) serves the periodic
// evaluations (train.eval_every). Throws std::invalid_argument on inconsistent options.
OnPolicyResult TrainOnPolicy(const OnPolicyConfig& config, const VecEnvFactory& make_env,
                             VecEnv* eval_env, uint64_t seed, const OnPolicyHooks& hooks = {});

}  // namespace wingman::learner
