#include "report/run_eval.h"

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "report/set_cache.h"
#include "worker/training_scenarios.h"

namespace wingman::report {

EvalRequest EvalRequestOf(const AppConfig& config) {
  EvalRequest req;
  req.seed = config.seed;
  req.scenarios = ScenarioOptionsOf(config);
  req.env = config.env;
  return req;
}

std::filesystem::path SetCacheDirOf(const AppConfig& config) {
  return config.eval.set_cache ? SetCache::DefaultDir() : std::filesystem::path{};
}

TierRequest TierRequestOf(const AppConfig& config, int64_t episodes) {
  TierRequest r;
  r.scenarios = ScenarioOptionsOf(config);
  r.env = config.env;
  r.seed = config.seed;
  r.episodes = episodes;
  r.set_cache = SetCacheDirOf(config);
  return r;
}

nlohmann::json RunTestTiers(const AppConfig& config, const std::filesystem::path& checkpoint) {
  const std::vector<std::string> tiers = ResolveTiers(config.eval.tiers, ScenarioOptionsOf(config));
  if (tiers.empty() || checkpoint.empty()) return nlohmann::json::array();
  return EvaluateCheckpointTiers(checkpoint, TierRequestOf(config, config.eval.episodes), tiers,
                                 config.eval.envs);
}

void AddTestTiers(const RunDir& dir, const nlohmann::json& tiers,
                  const std::filesystem::path& checkpoint, nlohmann::json* summary) {
  (*summary)["test_tiers"] = tiers;
  (*summary)["test_tiers_checkpoint"] = std::filesystem::relative(checkpoint, dir.root()).string();
}

nlohmann::json WriteTestTiers(const AppConfig& config, const RunDir& dir,
                              const std::filesystem::path& checkpoint) {
  const nlohmann::json tiers = RunTestTiers(config, checkpoint);
  if (tiers.empty()) return tiers;
  WriteFileAtomic(dir.root() / "test_tiers.json", tiers.dump(2) + "\n");
  nlohmann::json summary = nlohmann::json::object();
  if (std::filesystem::exists(dir.summary_file())) {
    std::ifstream in(dir.summary_file());
    summary = nlohmann::json::parse(in, nullptr, false);
    if (!summary.is_object()) summary = nlohmann::json::object();
  }
  AddTestTiers(dir, tiers, checkpoint, &summary);
  WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
  return tiers;
}

std::shared_ptr<const worker::EnvScenarios> MakeEvalScenarioSet(planner::ScenarioLibrary& library,
                                                                const AppConfig& config) {
  if (config.eval.set != "validation") {
    return worker::MakeEnvScenarios(
        planner::EvenlySpread(worker::NonEmptySet(library, config.eval.set), config.eval.episodes),
        config.env);
  }
  const std::vector<planner::Scenario> set = AvoidableValidation(library, config.env, SetCacheDirOf(config));
  if (set.empty()) throw ConfigError("the scenario set 'validation' is empty (see the scenarios section)");
  return worker::MakeEnvScenarios(planner::EvenlySpread(set, config.eval.episodes), config.env);
}

EvalEnvironment::EvalEnvironment(const AppConfig& config)
    : library(ScenarioOptionsOf(config), config.seed),
      set(MakeEvalScenarioSet(library, config)),
      env(set, static_cast<int>(std::min<int64_t>(config.eval.envs, config.eval.episodes)),
          config.seed + 1000003, worker::ScenarioOrder::kCycle) {}

}  // namespace wingman::report
