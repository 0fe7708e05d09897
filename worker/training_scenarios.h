// The scenario sets of a run's config as the environments take them: one set of the config's
// scenario library (train, validation, held-out starts, held-out maps), a worker's training set
// without the raw FM² paths, and a process's training feed (library or stream). Plans with the
// planner; worker/training_feed.h holds what a worker needs without it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/app_config.h"
#include "planner/scenario_generator.h"
#include "worker/env_batch.h"
#include "worker/scenario_feed.h"

namespace wingman::worker {

// "train" | "validation" | "held_out" | "held_out_maps"; throws ConfigError for another name.
planner::ScenarioSet ParseScenarioSet(const std::string& name);

// One set of the library (train, held_out, held_out_maps); throws ConfigError when it is empty
// (e.g. scenarios.held_out = 0).
const std::vector<planner::Scenario>& NonEmptySet(planner::ScenarioLibrary& library,
                                                  const std::string& set);

// The prepared scenarios of one set of the config's scenario library (NonEmptySet).
std::shared_ptr<const EnvScenarios> MakeScenarioSet(planner::ScenarioLibrary& library,
                                                    const AppConfig& config, const std::string& set);

// A worker's training scenarios, planned by a library that is gone when this returns, without
// the raw FM² paths (only plots draw them). `wingman worker` prepares them for its environments
// and gives the planner's freed memory back (malloc_trim), so a worker keeps only what it flies.
std::vector<planner::Scenario> PlanTrainingScenarios(const AppConfig& config);

// Where a process's training environments get their scenarios (worker/scenario_feed.h):
// scenarios.mode = stream: fresh cities of stream `stream` (one per worker process), planned by a
// background thread; library: the fixed training set of the config's library.
std::shared_ptr<ScenarioFeed> MakeTrainingFeed(const AppConfig& config, uint64_t stream);

}  // namespace wingman::worker
