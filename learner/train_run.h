// `wingman train --transport inproc`: one process trains either family on its environments and
// writes the run folder: metrics.jsonl rows, checkpoints/*.wnet (step-N.wnet during training,
// final.wnet at the end), eval.json (the keys of `wingman eval --json`) and summary.json.
#pragma once

#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "common/app_config.h"
#include "common/run_dir.h"
#include "common/vec_env.h"
#include "learner/on_policy_trainer.h"

namespace wingman::learner {

// The DQN family (train.algo dqn | ddqn | dueling) on `env`: trains, checkpoints, evaluates on
// eval_env and writes eval.json and summary.json into `dir` (summary.json's "scenario_stream"
// from `scenario_stream`, read once training is done). Returns the final checkpoint.
std::filesystem::path RunDqnTrain(const AppConfig& config, const RunDir& dir, JsonlWriter& metrics,
                                  VecEnv& env, VecEnv& eval_env,
                                  const std::function<nlohmann::json()>& scenario_stream);

// The on-policy family (a2c | a3c | ppo, actor-critic architecture "ac-v1 ..."), the same way,
// each actor on the environments of `make_envs`.
std::filesystem::path RunOnPolicyTrain(const AppConfig& config, const RunDir& dir,
                                       JsonlWriter& metrics, const VecEnvFactory& make_envs,
                                       VecEnv& eval_env,
                                       const std::function<nlohmann::json()>& scenario_stream);

}  // namespace wingman::learner
