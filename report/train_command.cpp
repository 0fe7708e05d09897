#include "report/train_command.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "common/run_dir.h"
#include "learner/train_config.h"
#include "learner/train_run.h"
#include "report/run_eval.h"
#include "worker/training_feed.h"
#include "worker/training_scenarios.h"

namespace wingman::report {

namespace fs = std::filesystem;

TrainCommandSummary RunTrainCommand(const TrainCommandRequest& request) {
  const AppConfig& config = request.config;
  if (request.transport != "inproc") {
    throw ConfigError("--transport '" + request.transport +
                      "': `wingman train` runs in one process (inproc); distributed training over "
                      "DDS is `wingman launch`");
  }
  const std::string name = config.run.name.empty() ? RunDir::NewRunName("train") : config.run.name;
  RunDir dir(fs::path(config.run.dir) / name);
  SetupLogging(dir.logs_dir() / "learner.log", config.run.log_level);
  AppConfig printed = config;  // PrintConfig visits the config through a non-const reference
  WriteFileAtomic(dir.config_file(), PrintConfig(printed));
  JsonlWriter metrics = dir.OpenMetrics(config.run.tensorboard);
  spdlog::info("run folder {}", dir.root().string());

  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  auto train_set = worker::MakeTrainingFeed(config, 0);
  auto eval_set = MakeEvalScenarioSet(library, config);
  spdlog::info("training on {} ({} scenarios now), {} {} scenarios; {} envs, algo {}, budget {}",
               config.scenarios.mode == "stream" ? "a stream of fresh cities" : "the library",
               train_set->Window(0)->size(), eval_set->size(), config.eval.set, config.train.envs,
               config.train.algo, config.train.budget);
  worker::EnvBatch eval_env(eval_set, std::min(config.eval.envs, config.eval.episodes),
                            config.seed + 1000003, worker::ScenarioOrder::kCycle);
  const auto feed_json = [&] { return worker::FeedJson(*train_set); };
  TrainCommandSummary summary{dir.root()};
  if (learner::IsOnPolicyAlgo(config.train.algo)) {  // A2C / A3C / PPO
    summary.final_checkpoint = learner::RunOnPolicyTrain(
        config, dir, metrics, worker::TrainEnvFactory(train_set), eval_env, feed_json);
  } else {
    worker::EnvBatch env(train_set, config.train.envs, config.seed);
    summary.final_checkpoint = learner::RunDqnTrain(config, dir, metrics, env, eval_env, feed_json);
  }
  WriteTestTiers(config, dir, summary.final_checkpoint);
  return summary;
}

}  // namespace wingman::report
