#include "worker/training_scenarios.h"

#include "planner/scenario_stream.h"
#include "worker/training_feed.h"

namespace wingman::worker {

planner::ScenarioSet ParseScenarioSet(const std::string& name) {
  if (name == "train") return planner::ScenarioSet::kTrain;
  if (name == "validation") return planner::ScenarioSet::kValidation;
  if (name == "held_out") return planner::ScenarioSet::kHeldOut;
  if (name == "held_out_maps") return planner::ScenarioSet::kHeldOutMaps;
  throw ConfigError("scenario set '" + name + "': use train, validation, held_out or held_out_maps");
}

const std::vector<planner::Scenario>& NonEmptySet(planner::ScenarioLibrary& library,
                                                  const std::string& set) {
  const std::vector<planner::Scenario>& scenarios = library.Get(ParseScenarioSet(set));
  if (scenarios.empty()) {
    throw ConfigError("the scenario set '" + set + "' is empty (see the scenarios section)");
  }
  return scenarios;
}

std::shared_ptr<const EnvScenarios> MakeScenarioSet(planner::ScenarioLibrary& library,
                                                    const AppConfig& config, const std::string& set) {
  return MakeEnvScenarios(NonEmptySet(library, set), config.env);
}

std::vector<planner::Scenario> PlanTrainingScenarios(const AppConfig& config) {
  if (config.scenarios.mode != "library") {
    throw ConfigError("scenarios.mode = '" + config.scenarios.mode + "': only a library has a fixed training set");
  }
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  std::vector<planner::Scenario> scenarios = NonEmptySet(library, "train");
  for (auto& s : scenarios) s.slave_raw_path = {};  // only plots (wingman plan, reports) draw it
  return scenarios;
}

std::shared_ptr<ScenarioFeed> MakeTrainingFeed(const AppConfig& config, uint64_t stream) {
  const planner::ScenarioOptions options = ScenarioOptionsOf(config);
  const EnvOptions env = TrainingEnvOptions(config);
  if (options.mode == "library") {
    planner::ScenarioLibrary library(options, config.seed);
    return std::make_shared<ScenarioFeed>(MakeEnvScenarios(NonEmptySet(library, "train"), env));
  }
  const uint64_t seed = config.seed;
  return std::make_shared<ScenarioFeed>(
      [options, seed, stream](uint64_t k) { return planner::PlanStreamCity(options, seed, stream, k); }, env,
      options.stream_window, options.stream_refresh_steps, options.stream_wait);
}

}  // namespace wingman::worker
