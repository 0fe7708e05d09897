#include "report/play.h"

#include <filesystem>
#include <fstream>
#include <span>

#include "learner/nn/checkpoint.h"
#include "planner/scenario_generator.h"
#include "planner/svg.h"

namespace wingman::report {

std::unique_ptr<PlayPolicy> PlayPolicy::Make(const std::string& text, int obs_dim) {
  auto p = std::unique_ptr<PlayPolicy>(new PlayPolicy);
  if (worker::ParseBaseline(text, &p->baseline_)) return p;
  if (!std::filesystem::is_regular_file(text)) {
    throw ConfigError("--policy '" + text +
                      "': neither random, straight, avoider nor a checkpoint file");
  }
  learner::nn::Checkpoint c;
  learner::nn::NetworkSpec spec;
  try {
    c = learner::nn::ReadCheckpoint(text);
    spec = learner::nn::NetworkSpec::Parse(c.architecture);
  } catch (const std::exception& e) {  // a malformed checkpoint is bad input
    throw ConfigError("--policy '" + text + "': " + e.what());
  }
  if (spec.obs_dim != obs_dim || spec.num_actions != worker::kNumActions) {
    throw ConfigError("--policy '" + text + "': the network takes " +
                      std::to_string(spec.obs_dim) + " observations and has " +
                      std::to_string(spec.num_actions) + " actions; this environment has " +
                      std::to_string(obs_dim) + " observations (env.observation) and " +
                      std::to_string(worker::kNumActions) + " actions");
  }
  p->net_ = std::make_unique<learner::nn::QNetwork>(spec);
  p->net_->SetParameters(c.params);
  return p;
}

int PlayPolicy::Act(worker::UavEnv& env, const std::vector<float>& obs) {
  if (!net_) {
    switch (baseline_) {
      case worker::Baseline::kRandom: return worker::RandomAction(env);
      case worker::Baseline::kStraight: return worker::StraightAction();
      case worker::Baseline::kAvoider: return worker::AvoiderAction(env);
    }
  }
  int32_t action = 0;
  net_->GreedyActions(Eigen::Map<const Eigen::MatrixXf>(obs.data(), env.obs_dim(), 1),
                      std::span<int32_t>(&action, 1));
  return action;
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

PlayOutcome FlyEpisodes(worker::UavEnv& env, PlayPolicy& policy, int episodes,
                        const std::function<void(int, const worker::EpisodeRecord&)>& on_episode) {
  std::vector<float> obs(env.obs_dim());
  PlayOutcome out;
  const size_t scenarios = env.scenarios().size();
  for (int i = 0; i < episodes; ++i) {
    env.ResetTo(static_cast<size_t>(i) % scenarios, obs.data());
    worker::StepResult r;
    while (r.outcome == worker::Outcome::kNone) r = env.Step(policy.Act(env, obs), obs.data());
    worker::EpisodeRecord ep = env.TakeLastEpisode();
    out.counts.Add(ep.outcome);
    out.total_return += ep.episode_return;
    out.total_length += ep.length;
    if (on_episode) on_episode(i, ep);
    out.episodes.push_back(std::move(ep));
  }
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
