// `wingman train --algo dqn|ddqn|dueling --transport inproc [--budget STEPS] [--envs E]`
// Trains the DQN family in one process: E environments (worker::EnvBatch) and the learner
// (learner/trainer.h), no DDS. Writes a run folder (common/run_dir.h): config.yaml, logs/,
// metrics.jsonl (learner metrics and evaluations), checkpoints/ (network checkpoints,
// docs/checkpoint-format.md), eval.json (the final greedy evaluation on the held-out starts) and
// summary.json. Prints a progress line (steps/s, updates/s, episodes, success rate).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "app/command.h"
#include "app/learner_env.h"
#include "app/train_on_policy.h"
#include "common/run_dir.h"
#include "common/run_record.h"
#include "learner/nn/checkpoint.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  ConfigArgs config;
  std::string algo;
  std::string transport = "inproc";
  int64_t budget = 0;
  int envs = 0;
  std::string memory;  // on-policy family: none | lstm
};

std::string CheckpointMetadata(const AppConfig& config, const learner::QLearner& learner,
                               const learner::TrainProgress& p) {
  return nlohmann::json{{"algo", config.train.algo},       {"learner", learner.name()},
                        {"env_steps", p.env_steps},        {"updates", p.updates},
                        {"observation", config.env.observation},
                        {"collision", config.env.collision}, {"seed", config.seed}}
      .dump();
}

int RunTrain(const TrainArgs& args) {
  std::vector<std::string> extra;
  if (!args.algo.empty()) extra.push_back("train.algo=" + args.algo);
  if (args.budget > 0) extra.push_back("train.budget=" + std::to_string(args.budget));
  if (args.envs > 0) extra.push_back("train.envs=" + std::to_string(args.envs));
  if (!args.memory.empty()) {
    extra.push_back("a3c.network.memory=" + args.memory);
    extra.push_back("ppo.network.memory=" + args.memory);
  }
  AppConfig config = ResolveAppConfig(args.config, extra);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (args.transport != "inproc") {
    throw ConfigError("--transport '" + args.transport +
                      "': `wingman train` runs in one process (inproc); distributed training over "
                      "DDS is `wingman launch`");
  }
  const std::string name = config.run.name.empty() ? RunDir::NewRunName("train") : config.run.name;
  RunDir dir(fs::path(config.run.dir) / name);
  SetupLogging(dir.logs_dir() / "learner.log", config.run.log_level);
  WriteFileAtomic(dir.config_file(), PrintConfig(config));
  JsonlWriter metrics = dir.OpenMetrics(config.run.tensorboard);
  spdlog::info("run folder {}", dir.root().string());

  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  auto train_set = MakeTrainingFeed(config, 0);
  auto eval_set = MakeEvalScenarioSet(library, config);
  spdlog::info("training on {} ({} scenarios now), {} {} scenarios; {} envs, algo {}, budget {}",
               config.scenarios.mode == "stream" ? "a stream of fresh cities" : "the library",
               train_set->Window(0)->size(), eval_set->size(), config.eval.set, config.train.envs,
               config.train.algo, config.train.budget);
  worker::EnvBatch eval_env(eval_set, std::min(config.eval.envs, config.eval.episodes),
                            config.seed + 1000003, worker::ScenarioOrder::kCycle);
  if (IsOnPolicyAlgo(config.train.algo)) {  // A2C / A3C / PPO: app/train_on_policy.h
    return RunOnPolicyTrain(config, dir, metrics, train_set, eval_env);
  }
  worker::EnvBatch env(train_set, config.train.envs, config.seed);

  learner::TrainHooks hooks;
  hooks.metrics = [&](const nlohmann::json& j) { metrics.Write(j); };
  hooks.progress = [](const learner::TrainProgress& p) {
    spdlog::info("steps {} ({:.0f}/s)  updates {} ({:.0f}/s)  episodes {}  success {:.3f} (last "
                 "100)  epsilon {:.3f}",
                 p.env_steps, p.steps_per_s, p.updates, p.updates_per_s, p.episodes,
                 p.success_rate, p.epsilon);
  };
  hooks.checkpoint = [&](const learner::QLearner& l, const learner::TrainProgress& p) {
    const fs::path file = dir.checkpoints_dir() / ("step-" + std::to_string(p.env_steps) + ".wnet");
    learner::nn::SaveCheckpoint(file, l.online(), CheckpointMetadata(config, l, p));
  };
  hooks.evaluated = [&](const learner::EvalResult& r, const learner::TrainProgress& p) {
    nlohmann::json j = EvalRecord("periodic", p.wall_s, p.env_steps, p.updates, r.ToJson());
    j["set"] = config.eval.set;
    metrics.Write(j);
    spdlog::info("evaluation at {} steps: success {:.3f}", p.env_steps, r.success_rate());
  };

  learner::TrainResult result =
      learner::Train(DqnTrainConfigOf(config), env, &eval_env, config.seed, hooks);
  const learner::TrainProgress& p = result.progress;
  const fs::path final_ckpt = dir.checkpoints_dir() / "final.wnet";
  learner::nn::SaveCheckpoint(final_ckpt, result.learner->online(),
                              CheckpointMetadata(config, *result.learner, p));

  const learner::EvalResult eval =
      learner::Evaluate(result.learner->online(), eval_env, config.eval.episodes);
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
  const nlohmann::json summary = {
      {"algo", config.train.algo},   {"transport", "inproc"},     {"envs", config.train.envs},
      {"env_steps", p.env_steps},    {"updates", p.updates},      {"episodes", p.episodes},
      {"wall_s", p.wall_s},          {"steps_per_s", p.steps_per_s},
      {"rejected_batches", result.learner->rejected_batches()},
      {"replay_rejected", result.replay_rejected},
      {"replay_memory_bytes", result.replay_memory_bytes},
      {"train_outcomes", train_outcomes}, {"final_eval", eval_json},
      {"scenario_stream", FeedJson(*train_set)}};
  WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
  spdlog::info(
      "done: {} steps, {} updates in {:.1f} s; {} success {:.3f} ({} of {}), "
      "checkpoint {}",
      p.env_steps, p.updates, p.wall_s, config.eval.set, eval.success_rate(), eval.successes,
      eval.episodes, final_ckpt.string());
  WriteTestTiers(config, dir, final_ckpt);
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<TrainArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algo", args->algo, "dqn | ddqn | dueling | a2c | a3c | ppo (sets train.algo)")
      ->check(CLI::IsMember({"dqn", "ddqn", "dueling", "a2c", "a3c", "ppo"}));
  cmd.add_option("--memory", args->memory,
                 "a2c/a3c/ppo: none | lstm (sets a3c.network.memory and ppo.network.memory)")
      ->check(CLI::IsMember({"none", "lstm"}));
  cmd.add_option("--transport", args->transport, "inproc: environments and learner in one process");
  cmd.add_option("--budget", args->budget, "environment steps (sets train.budget)");
  cmd.add_option("--envs", args->envs, "environments stepped at once (sets train.envs)");
  return [args] { return RunTrain(*args); };
}

}  // namespace

WINGMAN_COMMAND(train, "train", "train the DQN family in one process (no DDS); writes a run folder",
                50, Setup);

}  // namespace wingman::app
