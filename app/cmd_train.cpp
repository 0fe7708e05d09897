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
#include "common/run_dir.h"
#include "learner/train_config.h"
#include "learner/train_run.h"
#include "report/run_eval.h"
#include "worker/training_feed.h"
#include "worker/training_scenarios.h"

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
  auto train_set = worker::MakeTrainingFeed(config, 0);
  auto eval_set = report::MakeEvalScenarioSet(library, config);
  spdlog::info("training on {} ({} scenarios now), {} {} scenarios; {} envs, algo {}, budget {}",
               config.scenarios.mode == "stream" ? "a stream of fresh cities" : "the library",
               train_set->Window(0)->size(), eval_set->size(), config.eval.set, config.train.envs,
               config.train.algo, config.train.budget);
  worker::EnvBatch eval_env(eval_set, std::min(config.eval.envs, config.eval.episodes),
                            config.seed + 1000003, worker::ScenarioOrder::kCycle);
  if (learner::IsOnPolicyAlgo(config.train.algo)) {  // A2C / A3C / PPO
    const fs::path final_ckpt =
        learner::RunOnPolicyTrain(config, dir, metrics, worker::TrainEnvFactory(train_set), eval_env,
                                  [&] { return worker::FeedJson(*train_set); });
    report::WriteTestTiers(config, dir, final_ckpt);
    return kExitOk;
  }
  worker::EnvBatch env(train_set, config.train.envs, config.seed);
  const fs::path final_ckpt = learner::RunDqnTrain(config, dir, metrics, env, eval_env, [&] {
    return worker::FeedJson(*train_set);
  });
  report::WriteTestTiers(config, dir, final_ckpt);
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
