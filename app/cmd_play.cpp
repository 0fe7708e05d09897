// `wingman play --policy random|straight|avoider|CHECKPOINT [--episodes N]
//               [--scenario near-start|middle|near-goal] [--set-name held-out|train|held-out-maps]
//               [--svg FILE] [--json]`
// Flies episodes of the UAV avoidance environment (worker/uav_env.h) on the planner's scenarios,
// one scenario after the other in the set's order, and prints the outcome counts. --svg draws the
// first episode with the planner's SVG views (planner/svg.h): buildings, the master paths, the
// slave's global path, the flown path and where the episode ended.
#include <cstdio>
#include <iostream>

#include "app/command.h"
#include "planner/scenario_generator.h"
#include "report/play.h"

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

int RunPlay(const PlayArgs& args) {
  AppConfig config = ResolveAppConfig(args.config);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (!args.scenario.empty() && !planner::ParseConflictPlace(args.scenario, nullptr)) {
    throw ConfigError("--scenario '" + args.scenario + "': use near-start, middle or near-goal");
  }
  if (args.episodes < 1) {
    throw ConfigError("--episodes must be >= 1, got " + std::to_string(args.episodes));
  }
  auto set = worker::MakeEnvScenarios(report::PlayScenarios(config, args.set_name, args.scenario), config.env);
  auto policy = report::MakePlayPolicy(args.policy, set->obs_dim());
  const report::PlayOutcome outcome = report::FlyEpisodes(
      set, config.seed, *policy, args.episodes, [&](int i, const worker::EpisodeRecord& ep) {
        if (args.json) return;
        std::printf("%4d  %-28s %-19s steps %4u  return %8.2f  min separation %5.2f\n", i,
                    ep.scenario.c_str(), worker::ToString(ep.outcome), ep.length,
                    ep.episode_return, ep.min_separation);
      });
  if (!args.svg.empty()) report::WritePlaySvg(args.svg, *set, outcome.episodes.front(), args.policy);

  if (args.json) {
    std::cout << report::PlayJson(config, args.policy, args.set_name, outcome).dump() << std::endl;
  } else {
    const double n = args.episodes;
    const worker::OutcomeCounts& counts = outcome.counts;
    std::printf("%s on %d %s episodes (%s collision, %s observation): goal %lu, "
                "collision_building %lu, collision_master %lu, out_of_map %lu, timeout %lu; "
                "success rate %.3f, mean return %.2f\n",
                args.policy.c_str(), args.episodes, args.set_name.c_str(),
                config.env.collision.c_str(), config.env.observation.c_str(),
                counts[worker::Outcome::kGoal], counts[worker::Outcome::kCollisionBuilding],
                counts[worker::Outcome::kCollisionMaster], counts[worker::Outcome::kOutOfMap],
                counts[worker::Outcome::kTimeout], counts[worker::Outcome::kGoal] / n,
                outcome.total_return / n);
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
