#include "report/play.h"

#include <filesystem>
#include <fstream>

#include "learner/evaluation.h"
#include "planner/scenario_generator.h"
#include "planner/svg.h"
#include "report/evaluation.h"
#include "worker/baselines.h"
#include "worker/env_batch.h"

namespace wingman::report {

std::unique_ptr<learner::ActingPolicy> MakePlayPolicy(const std::string& text, int obs_dim) {
  worker::Baseline baseline;
  if (worker::ParseBaseline(text, &baseline)) return MakeBaselinePolicy(text, obs_dim);
  if (!std::filesystem::is_regular_file(text)) {
    throw ConfigError("--policy '" + text +
                      "': neither random, straight, avoider nor a checkpoint file");
  }
  std::unique_ptr<learner::ActingPolicy> policy;
  try {
    policy = LoadPolicy(text, 1);      // FlyEpisodes flies one environment
  } catch (const std::exception& e) {  // a malformed checkpoint is bad input
    throw ConfigError("--policy '" + text + "': " + e.what());
  }
  if (policy->obs_dim() != obs_dim || policy->num_actions() != worker::kNumActions) {
    throw ConfigError("--policy '" + text + "': the network takes " +
                      std::to_string(policy->obs_dim()) + " observations and has " +
                      std::to_string(policy->num_actions()) + " actions; this environment has " +
                      std::to_string(obs_dim) + " observations (env.observation) and " +
                      std::to_string(worker::kNumActions) + " actions");
  }
  return policy;
}

std::vector<planner::Scenario> PlayScenarios(const AppConfig& config, const std::string& set_name,
                                             const std::string& place) {
  planner::ScenarioSet which;
  if (set_name == "held-out") which = planner::ScenarioSet::kHeldOut;
  else if (set_name == "train") which = planner::ScenarioSet::kTrain;
  else if (set_name == "held-out-maps") which = planner::ScenarioSet::kHeldOutMaps;
  else throw ConfigError("--set-name '" + set_name + "': use held-out, train or held-out-maps");
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  std::vector<planner::Scenario> out;
  for (const planner::Scenario& s : library.Get(which)) {
    if (place.empty() || place == planner::ToString(s.place)) out.push_back(s);
  }
  if (out.empty()) {
    throw ConfigError("no " + set_name + " scenarios" +
                      (place.empty() ? "" : " of place '" + place + "'") +
                      " (see scenarios.places and scenarios." +
                      (set_name == "train" ? "train_per_place)" : "held_out)"));
  }
  return out;
}

PlayOutcome FlyEpisodes(std::shared_ptr<const worker::EnvScenarios> set, uint64_t seed,
                        learner::ActingPolicy& policy, int episodes,
                        const std::function<void(int, const worker::EpisodeRecord&)>& on_episode) {
  // One env cycling from scenario 0 with stride 1: episode i flies scenario i modulo the size.
  worker::EnvBatch env(set, 1, seed, worker::ScenarioOrder::kCycle);
  PlayOutcome out;
  learner::Evaluate(policy, env, episodes, [&](const EpisodeEnd& end, int64_t i) {
    const worker::PreparedScenario& sc = (*set)[static_cast<size_t>(i) % set->size()];
    worker::EpisodeRecord ep;
    ep.outcome = static_cast<worker::Outcome>(end.outcome);
    ep.episode_return = end.episode_return;
    ep.length = end.length;
    ep.min_separation = end.min_separation;
    ep.scenario_index = static_cast<size_t>(i) % set->size();
    ep.scenario = sc.name;
    ep.place = sc.source->place;
    ep.source = sc.source;
    ep.path = end.path;
    out.counts.Add(ep.outcome);
    out.total_return += ep.episode_return;
    out.total_length += ep.length;
    if (on_episode) on_episode(static_cast<int>(i), ep);
    out.episodes.push_back(std::move(ep));
  });
  return out;
}

nlohmann::json PlayJson(const AppConfig& config, const std::string& policy, const std::string& set_name,
                        const PlayOutcome& outcome) {
  const int episodes = static_cast<int>(outcome.episodes.size());
  const double n = episodes;
  nlohmann::json j;
  j["policy"] = policy;
  j["set"] = set_name;
  j["collision"] = config.env.collision;
  j["observation"] = config.env.observation;
  j["episodes"] = episodes;
  for (int o = 1; o < worker::kNumOutcomes; ++o) {
    j[worker::ToString(static_cast<worker::Outcome>(o))] = outcome.counts.n[o];
  }
  j["success_rate"] = outcome.counts[worker::Outcome::kGoal] / n;
  j["mean_return"] = outcome.total_return / n;
  j["mean_length"] = outcome.total_length / n;
  return j;
}

void WritePlaySvg(const std::string& file, const worker::EnvScenarios& set,
                  const worker::EpisodeRecord& ep, const std::string& policy) {
  const planner::Scenario& sc = *set[ep.scenario_index].source;
  std::vector<planner::SvgLayer> layers;
  for (size_t m = 0; m < set[ep.scenario_index].masters.size(); ++m) {
    layers.push_back({sc.masters[m].path, "#d62728", "master " + std::to_string(m) + " path"});
  }
  layers.push_back({sc.slave_path, "#7f7f7f", "slave global path", /*dashed=*/true});
  planner::Path flown;
  for (size_t i = 0; i + 2 < ep.path.size(); i += 3) {
    flown.emplace_back(ep.path[i], ep.path[i + 1], ep.path[i + 2]);
  }
  layers.push_back({flown, "#1f77b4", "flown (" + policy + ")", false, 2.0});
  std::vector<planner::SvgMarker> markers = {
      {sc.start, "#2ca02c", "start"},
      {sc.goal, "#9467bd", "goal"},
      {flown.back(), "#000000", std::string("end: ") + worker::ToString(ep.outcome)}};
  const std::string title = ep.scenario + ": " + worker::ToString(ep.outcome) + " after " +
                            std::to_string(ep.length) + " steps, min separation " +
                            std::to_string(ep.min_separation).substr(0, 4);
  std::ofstream out(file);
  if (!out) throw ConfigError("--svg '" + file + "': cannot write the file");
  out << planner::RenderSvg(*sc.map, layers, markers, title);
}

}  // namespace wingman::report
