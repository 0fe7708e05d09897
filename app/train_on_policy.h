// `wingman train --algo a2c|a3c|ppo [--memory lstm] --transport inproc`: the on-policy family's
// part of the train command. cmd_train.cpp prepares the run folder, the scenario sets and the
// evaluation environment as for the DQN family and hands over here; this file builds the
// actors' environments (worker::EnvBatch), runs learner::TrainOnPolicy and
// writes the same run folder layout: metrics.jsonl rows, checkpoints/*.wnet (actor-critic
// architecture "ac-v1 ..."), eval.json (the keys of `wingman eval --json`) and summary.json.
#pragma once

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <string>

#include "app/app_config.h"
#include "app/learner_env.h"
#include "common/run_dir.h"
#include "common/run_record.h"
#include "learner/nn/checkpoint.h"
#include "learner/on_policy_trainer.h"

namespace wingman::app {

inline bool IsOnPolicyAlgo(const std::string& algo) {
  return algo == "a2c" || algo == "a3c" || algo == "ppo";
}

inline learner::OnPolicyConfig OnPolicyConfigOf(const AppConfig& config) {
  learner::OnPolicyConfig c;
  c.algo = config.train.algo;
  c.a3c = config.a3c;
  c.ppo = config.ppo;
  c.train = config.train;
  c.eval = config.eval;
  return c;
}

// Environments of actor k: its own EnvBatch on the training scenarios, seeded apart.
inline learner::VecEnvFactory TrainEnvFactory(std::shared_ptr<worker::ScenarioFeed> feed) {
  return [feed](int, int num_envs, uint64_t seed) -> std::unique_ptr<VecEnv> {
    return std::make_unique<worker::EnvBatch>(feed, num_envs, seed);
  };
}

inline std::string OnPolicyCheckpointMetadata(const AppConfig& config,
                                              const learner::TrainProgress& p) {
  return nlohmann::json{{"algo", config.train.algo},
                        {"env_steps", p.env_steps},
                        {"updates", p.updates},
                        {"observation", config.env.observation},
                        {"collision", config.env.collision},
                        {"seed", config.seed}}
      .dump();
}

// Trains, checkpoints, evaluates on eval_env and writes eval.json and summary.json into `dir`.
inline int RunOnPolicyTrain(const AppConfig& config, const RunDir& dir, JsonlWriter& metrics,
                            std::shared_ptr<worker::ScenarioFeed> train_set, VecEnv& eval_env) {
  namespace fs = std::filesystem;
  const learner::OnPolicyConfig c = OnPolicyConfigOf(config);
  learner::OnPolicyHooks hooks;
  hooks.metrics = [&](const nlohmann::json& j) { metrics.Write(j); };
  hooks.progress = [](const learner::TrainProgress& p) {
    spdlog::info("steps {} ({:.0f}/s)  updates {} ({:.1f}/s)  episodes {}  success {:.3f} (last 100)",
                 p.env_steps, p.steps_per_s, p.updates, p.updates_per_s, p.episodes,
                 p.success_rate);
  };
  hooks.checkpoint = [&](const learner::nn::ActorCritic& net, const learner::TrainProgress& p) {
    const fs::path file = dir.checkpoints_dir() / ("step-" + std::to_string(p.env_steps) + ".wnet");
    learner::nn::SaveCheckpoint(file, net, OnPolicyCheckpointMetadata(config, p));
  };
  hooks.evaluated = [&](const learner::EvalResult& r, const learner::TrainProgress& p) {
    nlohmann::json j = EvalRecord("periodic", p.wall_s, p.env_steps, p.updates, r.ToJson());
    j["set"] = config.eval.set;
    metrics.Write(j);
    spdlog::info("evaluation at {} steps: success {:.3f}", p.env_steps, r.success_rate());
  };
  learner::OnPolicyResult result =
      learner::TrainOnPolicy(c, TrainEnvFactory(train_set), &eval_env, config.seed, hooks);
  const learner::TrainProgress& p = result.progress;
  const fs::path final_ckpt = dir.checkpoints_dir() / "final.wnet";
  learner::nn::SaveCheckpoint(final_ckpt, *result.policy, OnPolicyCheckpointMetadata(config, p));

  const learner::EvalResult eval =
      learner::EvaluatePolicy(*result.policy, eval_env, config.eval.episodes);
  nlohmann::json eval_json = eval.ToJson();
  eval_json["set"] = config.eval.set;
  {
    nlohmann::json rec = EvalRecord("final", p.wall_s, p.env_steps, p.updates, eval.ToJson());
    rec["set"] = config.eval.set;
    metrics.Write(rec);
  }
  eval_json["checkpoint"] = final_ckpt.string();
  WriteFileAtomic(dir.root() / "eval.json", eval_json.dump(2) + "\n");
  const nlohmann::json train_outcomes = result.outcomes.ToJson();
  const nlohmann::json summary = {{"algo", config.train.algo},
                                  {"transport", "inproc"},
                                  {"architecture", result.policy->spec().ToString()},
                                  {"envs", config.train.envs},
                                  {"env_steps", p.env_steps},
                                  {"updates", p.updates},
                                  {"episodes", p.episodes},
                                  {"wall_s", p.wall_s},
                                  {"steps_per_s", p.steps_per_s},
                                  {"segments", result.segments},
                                  {"stale_segments", result.stale_segments},
                                  {"rejected_segments", result.rejected_segments},
                                  {"mean_lag", result.mean_lag},
                                  {"max_lag", result.max_lag},
                                  {"train_outcomes", train_outcomes},
                                  {"final_eval", eval_json},
                                  {"scenario_stream", FeedJson(*train_set)}};
  WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
  spdlog::info(
      "done: {} steps, {} updates in {:.1f} s; {} success {:.3f} ({} of {}), "
      "checkpoint {}",
      p.env_steps, p.updates, p.wall_s, config.eval.set, eval.success_rate(), eval.successes,
      eval.episodes, final_ckpt.string());
  WriteTestTiers(config, dir, final_ckpt);
  return 0;
}

}  // namespace wingman::app
