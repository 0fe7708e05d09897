// `wingman play`'s job: episodes of the UAV avoidance environment (worker/uav_env.h) flown by a
// baseline or a checkpoint's greedy policy, one scenario of a set after the other, their outcome
// counts as JSON, and the SVG views of one flown episode (planner/svg.h).
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/app_config.h"
#include "learner/acting_policy.h"
#include "planner/scenario.h"
#include "worker/episode.h"
#include "worker/prepared_scenario.h"

namespace wingman::report {

// The policy `wingman play --policy` names: random | straight | avoider (report's
// MakeBaselinePolicy), or a checkpoint file (LoadPolicy) whose network takes `obs_dim`
// observations. Throws ConfigError for anything else.
std::unique_ptr<learner::ActingPolicy> MakePlayPolicy(const std::string& text, int obs_dim);

// The scenarios of set `set_name` (held-out | train | held-out-maps), only those of conflict
// place `place` unless it is empty. Throws ConfigError for an unknown set or an empty selection.
std::vector<planner::Scenario> PlayScenarios(const AppConfig& config, const std::string& set_name,
                                             const std::string& place);

struct PlayOutcome {
  worker::OutcomeCounts counts;
  double total_return = 0, total_length = 0;
  std::vector<worker::EpisodeRecord> episodes;
};
// Flies `episodes` episodes in one environment seeded from `seed` (learner::Evaluate on a
// one-env worker::EnvBatch), episode i on scenario i modulo the set's size; `on_episode` sees
// each one as it ends.
PlayOutcome FlyEpisodes(std::shared_ptr<const worker::EnvScenarios> set, uint64_t seed,
                        learner::ActingPolicy& policy, int episodes,
                        const std::function<void(int, const worker::EpisodeRecord&)>& on_episode);

// The `wingman play --json` object.
nlohmann::json PlayJson(const AppConfig& config, const std::string& policy, const std::string& set_name,
                        const PlayOutcome& outcome);

// Writes the top and side views of episode `ep` to `file`: the masters' paths, the slave's global
// path, the flown path and where it ended. Throws ConfigError if the file cannot be written.
void WritePlaySvg(const std::string& file, const worker::EnvScenarios& set,
                  const worker::EpisodeRecord& ep, const std::string& policy);

}  // namespace wingman::report
