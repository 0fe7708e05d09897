#include "learner/train_run.h"

#include <spdlog/spdlog.h>

#include <string>

#include "common/run_record.h"
#include "learner/nn/checkpoint.h"
#include "learner/train_config.h"
#include "learner/trainer.h"

namespace wingman::learner {
namespace {

namespace fs = std::filesystem;

std::string DqnCheckpointMetadata(const AppConfig& config, const QLearner& learner,
                                  const TrainProgress& p) {
  return nlohmann::json{{"algo", config.train.algo},       {"learner", learner.name()},
                        {"env_steps", p.env_steps},        {"updates", p.updates},
                        {"observation", config.env.observation},
                        {"collision", config.env.collision}, {"seed", config.seed}}
      .dump();
}

// A periodic evaluation: its record in metrics.jsonl and a log line.
std::function<void(const EvalResult&, const TrainProgress&)> EvaluatedHook(const AppConfig& config,
                                                                         JsonlWriter& metrics) {
  return [&config, &metrics](const EvalResult& r, const TrainProgress& p) {
    nlohmann::json j = EvalRecord("periodic", p.wall_s, p.env_steps, p.updates, r.ToJson());
    j["set"] = config.eval.set;
    metrics.Write(j);
    spdlog::info("evaluation at {} steps: success {:.3f}", p.env_steps, r.success_rate());
  };
}

// The end of a run, after the final checkpoint and its evaluation: the "final" evaluation record,
// eval.json, summary.json (both families' fields, the family's own in `summary`) and the closing
// log line.
void WriteFinal(const AppConfig& config, const RunDir& dir, JsonlWriter& metrics,
                const TrainProgress& p, const EvalResult& eval, const fs::path& final_ckpt,
                nlohmann::json summary, const std::function<nlohmann::json()>& scenario_stream) {
  nlohmann::json eval_json = eval.ToJson();
  eval_json["set"] = config.eval.set;
  {
    nlohmann::json rec = EvalRecord("final", p.wall_s, p.env_steps, p.updates, eval.ToJson());
    rec["set"] = config.eval.set;
    metrics.Write(rec);
  }
  eval_json["checkpoint"] = final_ckpt.string();
  WriteFileAtomic(dir.root() / "eval.json", eval_json.dump(2) + "\n");
  summary.update({{"algo", config.train.algo},
                  {"transport", "inproc"},
                  {"envs", config.train.envs},
                  {"env_steps", p.env_steps},
                  {"updates", p.updates},
                  {"episodes", p.episodes},
                  {"wall_s", p.wall_s},
                  {"steps_per_s", p.steps_per_s},
                  {"final_eval", eval_json},
                  {"scenario_stream", scenario_stream()}});
  WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
  spdlog::info(
      "done: {} steps, {} updates in {:.1f} s; {} success {:.3f} ({} of {}), "
      "checkpoint {}",
      p.env_steps, p.updates, p.wall_s, config.eval.set, eval.success_rate(), eval.successes,
      eval.episodes, final_ckpt.string());
}

}  // namespace

fs::path RunDqnTrain(const AppConfig& config, const RunDir& dir, JsonlWriter& metrics, VecEnv& env,
                     VecEnv& eval_env, const std::function<nlohmann::json()>& scenario_stream) {
  TrainHooks hooks;
  hooks.metrics = [&](const nlohmann::json& j) { metrics.Write(j); };
  hooks.progress = [](const TrainProgress& p) {
    spdlog::info("steps {} ({:.0f}/s)  updates {} ({:.0f}/s)  episodes {}  success {:.3f} (last "
                 "100)  epsilon {:.3f}",
                 p.env_steps, p.steps_per_s, p.updates, p.updates_per_s, p.episodes,
                 p.success_rate, p.epsilon);
  };
  hooks.checkpoint = [&](const QLearner& l, const TrainProgress& p) {
    const fs::path file = dir.checkpoints_dir() / ("step-" + std::to_string(p.env_steps) + ".wnet");
    nn::SaveCheckpoint(file, l.online(), DqnCheckpointMetadata(config, l, p));
  };
  hooks.evaluated = EvaluatedHook(config, metrics);

  TrainResult result = Train(DqnTrainConfigOf(config), env, &eval_env, config.seed, hooks);
  const TrainProgress& p = result.progress;
  const fs::path final_ckpt = dir.checkpoints_dir() / "final.wnet";
  nn::SaveCheckpoint(final_ckpt, result.learner->online(),
                     DqnCheckpointMetadata(config, *result.learner, p));

  GreedyQPolicy greedy(result.learner->online());
  const EvalResult eval = Evaluate(greedy, eval_env, config.eval.episodes);
  WriteFinal(config, dir, metrics, p, eval, final_ckpt,
             {{"rejected_batches", result.learner->rejected_batches()},
              {"replay_rejected", result.replay_rejected},
              {"replay_memory_bytes", result.replay_memory_bytes},
              {"train_outcomes", result.outcomes.ToJson()}},
             scenario_stream);
  return final_ckpt;
}

fs::path RunOnPolicyTrain(const AppConfig& config, const RunDir& dir, JsonlWriter& metrics,
                          const VecEnvFactory& make_envs, VecEnv& eval_env,
                          const std::function<nlohmann::json()>& scenario_stream) {
  OnPolicyHooks hooks;
  hooks.metrics = [&](const nlohmann::json& j) { metrics.Write(j); };
  hooks.progress = [](const TrainProgress& p) {
    spdlog::info("steps {} ({:.0f}/s)  updates {} ({:.1f}/s)  episodes {}  success {:.3f} (last 100)",
                 p.env_steps, p.steps_per_s, p.updates, p.updates_per_s, p.episodes,
                 p.success_rate);
  };
  hooks.checkpoint = [&](const nn::ActorCritic& net, const TrainProgress& p) {
    const fs::path file = dir.checkpoints_dir() / ("step-" + std::to_string(p.env_steps) + ".wnet");
    nn::SaveCheckpoint(file, net, OnPolicyCheckpointMetadata(config, p));
  };
  hooks.evaluated = EvaluatedHook(config, metrics);
  OnPolicyResult result = TrainOnPolicy(OnPolicyConfigOf(config), make_envs, &eval_env, config.seed, hooks);
  const TrainProgress& p = result.progress;
  const fs::path final_ckpt = dir.checkpoints_dir() / "final.wnet";
  nn::SaveCheckpoint(final_ckpt, *result.policy, OnPolicyCheckpointMetadata(config, p));

  GreedyActorCriticPolicy greedy(*result.policy, eval_env.num_envs());
  const EvalResult eval = Evaluate(greedy, eval_env, config.eval.episodes);
  WriteFinal(config, dir, metrics, p, eval, final_ckpt,
             {{"architecture", result.policy->spec().ToString()},
              {"segments", result.segments},
              {"stale_segments", result.stale_segments},
              {"rejected_segments", result.rejected_segments},
              {"mean_lag", result.mean_lag},
              {"max_lag", result.max_lag},
              {"train_outcomes", result.outcomes.ToJson()}},
             scenario_stream);
  return final_ckpt;
}

}  // namespace wingman::learner
