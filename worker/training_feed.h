// What a worker process needs of its training feed without the planner (build/wingman-worker
// links no planner code): the training environments' options, and the scenario stream's figures
// for summary.json and the worker's closing line.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include <nlohmann/json.hpp>

#include "common/app_config.h"
#include "common/vec_env.h"
#include "worker/scenario_feed.h"

namespace wingman::worker {

// The training environments' options: the env section with the training variation on top.
EnvOptions TrainingEnvOptions(const AppConfig& config);

// The environments of an in-process actor (learner::VecEnvFactory): its own EnvBatch of
// `num_envs` on the training scenarios, seeded apart.
std::function<std::unique_ptr<VecEnv>(int actor, int num_envs, uint64_t seed)> TrainEnvFactory(
    std::shared_ptr<ScenarioFeed> feed);

// The scenario stream's figures for summary.json (zeros for a fixed set).
nlohmann::json FeedJson(const ScenarioFeed& feed);

// A worker's closing line on its scenario stream: cities planned, and the CPU planning took
// against the whole process' (the stream's cost to acting on a busy machine).
void LogFeed(uint32_t worker_id, const ScenarioFeed& feed);

}  // namespace wingman::worker
