// A run's evaluation scenarios and test tiers, from its config: the periodic evaluation's set
// (eval.set, spread over the conflict places), the planned-set cache (eval.set_cache) and the
// configured test tiers (eval.tiers) flown with a checkpoint and recorded in summary.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "common/app_config.h"
#include "common/run_dir.h"
#include "planner/scenario_generator.h"
#include "report/evaluation.h"
#include "report/tiers.h"
#include "worker/env_batch.h"

namespace wingman::report {

// An evaluation request (report/evaluation.h) of this config's scenarios, env section and seed.
EvalRequest EvalRequestOf(const AppConfig& config);

// Where the planned evaluation sets are kept (eval.set_cache; empty: planned every time).
std::filesystem::path SetCacheDirOf(const AppConfig& config);

// The test tiers' request for this config: its scenario options, env section and seed.
TierRequest TierRequestOf(const AppConfig& config, int64_t episodes = 1000);

// The configured test tiers (eval.tiers) of a run's final checkpoint: a JSON array, empty when
// none are configured.
nlohmann::json RunTestTiers(const AppConfig& config, const std::filesystem::path& checkpoint);

// A summary.json's record of the test tiers flown with `checkpoint`.
void AddTestTiers(const RunDir& dir, const nlohmann::json& tiers,
                  const std::filesystem::path& checkpoint, nlohmann::json* summary);

// Flies the configured test tiers with `checkpoint` and adds them to the run's summary.json as
// `test_tiers` (also written alone to test_tiers.json). Returns them (empty: none configured).
nlohmann::json WriteTestTiers(const AppConfig& config, const RunDir& dir,
                              const std::filesystem::path& checkpoint);

// The evaluation scenarios: config.eval.set, spread evenly (planner::EvenlySpread) to
// config.eval.episodes when that is fewer than the set holds, so that a short periodic evaluation
// covers every conflict place instead of the set's first place only.
// The validation set keeps its avoidable scenarios only (worker::KeepAvoidable), as the test tiers do.
std::shared_ptr<const worker::EnvScenarios> MakeEvalScenarioSet(planner::ScenarioLibrary& library,
                                                                const AppConfig& config);

// A learner process's evaluation environments: the config's scenario library, its evaluation set
// (MakeEvalScenarioSet) and min(eval.envs, eval.episodes) environments cycling through it.
struct EvalEnvironment {
  explicit EvalEnvironment(const AppConfig& config);
  planner::ScenarioLibrary library;
  std::shared_ptr<const worker::EnvScenarios> set;
  worker::EnvBatch env;
};

}  // namespace wingman::report
