// `wingman play --policy random|straight|avoider|CHECKPOINT [--episodes N]
//               [--scenario near-start|middle|near-goal] [--set-name held-out|train|held-out-maps]
//               [--svg FILE] [--json]`
// Flies episodes of the UAV avoidance environment (worker/uav_env.h) on the planner's scenarios,
// one scenario after the other in the set's order, and prints the outcome counts. --svg draws the
// first episode with the planner's SVG views (planner/svg.h): buildings, the master paths, the
// slave's global path, the flown path and where the episode ended.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "app/command.h"
#include "learner/nn/checkpoint.h"
#include "planner/scenario_generator.h"
#include "planner/svg.h"
#include "worker/baselines.h"
#include "worker/uav_env.h"

namespace wingman::app {
namespace {

struct PlayArgs {
  ConfigArgs config;
  std::string policy;
  int episodes = 10;
  std::string scenario;  // conflict place filter
  std::string set_name = "held-out";
  std::string svg;
  bool json = false;
};

// A policy: a baseline, or the greedy policy of a network checkpoint.
class PlayPolicy {
 public:
  static std::unique_ptr<PlayPolicy> Make(const std::string& text, int obs_dim) {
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
  int Act(worker::UavEnv& env, const std::vector<float>& obs) {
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

 private:
  worker::Baseline baseline_ = worker::Baseline::kStraight;
  std::unique_ptr<learner::nn::QNetwork> net_;
};

void WriteSvg(const std::string& file, const worker::EnvScenarios& set,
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

std::vector<planner::Scenario> LoadScenarios(const AppConfig& config, const PlayArgs& args) {
  planner::ScenarioSet which;
  if (args.set_name == "held-out") which = planner::ScenarioSet::kHeldOut;
  else if (args.set_name == "train") which = planner::ScenarioSet::kTrain;
  else if (args.set_name == "held-out-maps") which = planner::ScenarioSet::kHeldOutMaps;
  else throw ConfigError("--set-name '" + args.set_name + "': use held-out, train or held-out-maps");
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  std::vector<planner::Scenario> out;
  for (const planner::Scenario& s : library.Get(which)) {
    if (args.scenario.empty() || args.scenario == planner::ToString(s.place)) out.push_back(s);
  }
  if (out.empty()) {
    throw ConfigError("no " + args.set_name + " scenarios" +
                      (args.scenario.empty() ? "" : " of place '" + args.scenario + "'") +
                      " (see scenarios.places and scenarios." +
                      (args.set_name == "train" ? "train_per_place)" : "held_out)"));
  }
  return out;
}

int RunPlay(const PlayArgs& args) {
  AppConfig config = ResolveAppConfig(args.config);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (!args.scenario.empty() && !planner::ParseConflictPlace(args.scenario, nullptr)) {
    throw ConfigError("--scenario '" + args.scenario + "': use near-start, middle or near-goal");
  }
  if (args.episodes < 1) {
    throw ConfigError("--episodes must be >= 1, got " + std::to_string(args.episodes));
  }
  auto set = worker::MakeEnvScenarios(LoadScenarios(config, args), config.env);
  worker::UavEnv env(set, config.seed, 0);
  auto policy = PlayPolicy::Make(args.policy, env.obs_dim());

  std::vector<float> obs(env.obs_dim());
  worker::OutcomeCounts counts;
  double total_return = 0, total_length = 0;
  std::vector<worker::EpisodeRecord> episodes;
  for (int i = 0; i < args.episodes; ++i) {
    env.ResetTo(static_cast<size_t>(i) % set->size(), obs.data());
    worker::StepResult r;
    while (r.outcome == worker::Outcome::kNone) r = env.Step(policy->Act(env, obs), obs.data());
    worker::EpisodeRecord ep = env.TakeLastEpisode();
    counts.Add(ep.outcome);
    total_return += ep.episode_return;
    total_length += ep.length;
    if (!args.json) {
      std::printf("%4d  %-28s %-19s steps %4u  return %8.2f  min separation %5.2f\n", i,
                  ep.scenario.c_str(), worker::ToString(ep.outcome), ep.length,
                  ep.episode_return, ep.min_separation);
    }
    episodes.push_back(std::move(ep));
  }

  if (!args.svg.empty()) WriteSvg(args.svg, *set, episodes.front(), args.policy);

  const double n = args.episodes;
  nlohmann::json j;
  j["policy"] = args.policy;
  j["set"] = args.set_name;
  j["collision"] = config.env.collision;
  j["observation"] = config.env.observation;
  j["episodes"] = args.episodes;
  for (int o = 1; o < worker::kNumOutcomes; ++o) {
    j[worker::ToString(static_cast<worker::Outcome>(o))] = counts.n[o];
  }
  j["success_rate"] = counts[worker::Outcome::kGoal] / n;
  j["mean_return"] = total_return / n;
  j["mean_length"] = total_length / n;
  if (args.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("%s on %d %s episodes (%s collision, %s observation): goal %lu, "
                "collision_building %lu, collision_master %lu, out_of_map %lu, timeout %lu; "
                "success rate %.3f, mean return %.2f\n",
                args.policy.c_str(), args.episodes, args.set_name.c_str(),
                config.env.collision.c_str(), config.env.observation.c_str(),
                counts[worker::Outcome::kGoal], counts[worker::Outcome::kCollisionBuilding],
                counts[worker::Outcome::kCollisionMaster], counts[worker::Outcome::kOutOfMap],
                counts[worker::Outcome::kTimeout], counts[worker::Outcome::kGoal] / n,
                total_return / n);
  }
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<PlayArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--policy", args->policy,
                 "random | straight | avoider (scripted baselines) | a checkpoint file")
      ->required();
  cmd.add_option("--episodes", args->episodes, "episodes to fly (scenarios in the set's order)");
  cmd.add_option("--scenario", args->scenario, "only this conflict place: near-start|middle|near-goal");
  cmd.add_option("--set-name", args->set_name, "scenario set: held-out (default), train, held-out-maps");
  cmd.add_option("--svg", args->svg, "write top and side views of the first episode (SVG)");
  cmd.add_flag("--json", args->json, "print one JSON object with the outcome counts");
  return [args] { return RunPlay(*args); };
}

}  // namespace

WINGMAN_COMMAND(play, "play", "fly episodes of the UAV avoidance environment with a policy", 40,
                Setup);

}  // namespace wingman::app
