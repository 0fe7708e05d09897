// `wingman play`'s job: episodes of the UAV avoidance environment (worker/uav_env.h) flown by a
// baseline or a checkpoint's greedy policy, one scenario of a set after the other, their outcome
// counts as JSON, and the SVG views of one flown episode (planner/svg.h).
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/app_config.h"
#include "learner/nn/network.h"
#include "planner/scenario.h"
#include "worker/baselines.h"
#include "worker/episode.h"
#include "worker/prepared_scenario.h"
#include "worker/uav_env.h"

namespace wingman::report {

// A policy: a baseline, or the greedy policy of a network checkpoint.
class PlayPolicy {
 public:
  // `text`: random | straight | avoider, or a checkpoint file whose network takes `obs_dim`
  // observations. Throws ConfigError for anything else.
  static std::unique_ptr<PlayPolicy> Make(const std::string& text, int obs_dim);
  int Act(worker::UavEnv& env, const std::vector<float>& obs);

 private:
  PlayPolicy() = default;
  worker::Baseline baseline_ = worker::Baseline::kStraight;
  std::unique_ptr<learner::nn::QNetwork> net_;
};

// The scenarios of set `set_name` (held-out | train | held-out-maps), only those of conflict
// place `place` unless it is empty. Throws ConfigError for an unknown set or an empty selection.
std::vector<planner::Scenario> PlayScenarios(const AppConfig& config, const std::string& set_name,
                                             const std::string& place);

struct PlayOutcome {
  worker::OutcomeCounts counts;
  double total_return = 0, total_length = 0;
  std::vector<worker::EpisodeRecord> episodes;
};
// Flies `episodes` episodes, episode i on scenario i modulo the set's size; `on_episode` sees each
// one as it ends.
PlayOutcome FlyEpisodes(worker::UavEnv& env, PlayPolicy& policy, int episodes,
                        const std::function<void(int, const worker::EpisodeRecord&)>& on_episode);

// The `wingman play --json` object.
nlohmann::json PlayJson(const AppConfig& config, const std::string& policy, const std::string& set_name,
                        const PlayOutcome& outcome);

// Writes the top and side views of episode `ep` to `file`: the masters' paths, the slave's global
// path, the flown path and where it ended. Throws ConfigError if the file cannot be written.
void WritePlaySvg(const std::string& file, const worker::EnvScenarios& set,
                  const worker::EpisodeRecord& ep, const std::string& policy);

}  // namespace wingman::report
