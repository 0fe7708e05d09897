// `wingman plan`: FM² planning (and Ceres smoothing) on a map, timed, with an optional SVG.
//
//   wingman plan [--map SPEC] [--start x,y,z --goal x,y,z | --scenario near-start|middle|near-goal]
//                [--seed S] [--no-smooth] [--repeat N] [--json] [--svg FILE]
//
// Without --start/--goal it plans the slave of a generated scenario (default: middle), so the
// master's path is drawn too. Times are medians over --repeat full plans (both waves, descent,
// smoothing: nothing cached between repeats). Exit status: 0 planned, 1 no path, 2 bad input.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "app/command.h"
#include "planner/maps.h"
#include "planner/plan_command.h"
#include "planner/scenario_generator.h"

namespace wingman::app {
namespace {

using planner::FormatPoint;

struct PlanArgs {
  ConfigArgs config;
  std::string map;
  std::string start, goal, scenario;
  uint64_t seed = 0;
  bool seed_set = false;
  bool no_smooth = false;
  int repeat = 1;
  bool json = false;
  std::string svg;
};

// Start and goal: --start/--goal, or those of a generated scenario's slave (--scenario, default
// middle). Returns an exit status, kExitOk when `o` is ready to plan.
int PlanEndpoints(const PlanArgs& args, const AppConfig& config, planner::PlanCommandOptions* o) {
  if (!args.start.empty()) {
    if (!planner::ParsePoint(args.start, &o->start)) {
      std::cerr << "wingman plan: --start '" << args.start << "' is not x,y,z\n";
      return kExitBadInput;
    }
    if (!planner::ParsePoint(args.goal, &o->goal)) {
      std::cerr << "wingman plan: --goal '" << args.goal << "' is not x,y,z\n";
      return kExitBadInput;
    }
    return kExitOk;
  }
  o->scenario_name = args.scenario.empty() ? "middle" : args.scenario;
  planner::ConflictPlace place;
  if (!planner::ParseConflictPlace(o->scenario_name, &place)) {
    std::cerr << "wingman plan: --scenario '" << o->scenario_name << "' is not near-start, middle or near-goal\n";
    return kExitBadInput;
  }
  planner::ScenarioOptions so = ScenarioOptionsOf(config);
  try {
    auto list = planner::GenerateScenarios(config.map.spec, place, 1, so, config.seed);
    o->scenario = std::move(list.front());
  } catch (const planner::ScenarioError& e) {
    std::cerr << "wingman plan: " << e.what() << "\n";
    return kExitFailure;
  }
  o->start = o->scenario->start;
  o->goal = o->scenario->goal;
  return kExitOk;
}

void PrintPlan(const PlanArgs& args, const planner::PlanCommandOptions& o,
               const planner::PlanCommandSummary& s) {
  const planner::VoxelMap& map = *o.map;
  std::printf("map        %s (%s)\n", o.map_spec.c_str(), map.Describe().c_str());
  std::printf("start      %s  goal %s%s\n", FormatPoint(o.start).c_str(), FormatPoint(o.goal).c_str(),
              o.scenario ? ("  scenario " + o.scenario_name).c_str() : "");
  std::printf("status     %s: %s\n", planner::ToString(s.plan.summary.status), s.plan.summary.message.c_str());
  std::printf("timing     velocity %.2f ms, arrival %.2f ms, path %.3f ms, smooth %.2f ms, total %.2f ms (median of %zu)\n",
              s.velocity_ms, s.arrival_ms, s.path_ms, s.smooth_ms, s.total_ms, s.repeats);
  if (s.ok) {
    std::printf("path       %zu points, length %.1f cells (%.1f m), min clearance %.2f cells, %s\n",
                s.final_path.size(), s.length, s.length * map.cell_size(), s.min_clearance,
                s.collision_free ? "collision-free" : "IN COLLISION");
    std::printf("curvature  summed squared %.3f raw -> %.3f %s\n", s.curvature_raw, s.curvature_smoothed,
                s.smoothed ? ("smoothed (" + std::string(planner::ToString(s.smooth.summary.status)) + ")").c_str()
                           : "(not smoothed)");
  }
  if (!args.svg.empty()) std::printf("svg        %s\n", args.svg.c_str());
}

int RunPlan(const PlanArgs& args) {
  std::vector<std::string> sets;
  if (!args.map.empty()) sets.push_back("map.spec=" + args.map);
  if (args.seed_set) sets.push_back("seed=" + std::to_string(args.seed));
  if (args.no_smooth) sets.push_back("planner.smoothing=false");
  AppConfig config = ResolveAppConfig(args.config, sets);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  std::string why;
  if (!config.planner.fm2.IsValid(&why) || !config.planner.smooth.IsValid(&why)) {
    std::cerr << "wingman plan: invalid planner options: " << why << "\n";
    return kExitBadInput;
  }
  if (args.start.empty() != args.goal.empty()) {
    std::cerr << "wingman plan: --start and --goal go together\n";
    return kExitBadInput;
  }
  if (!args.start.empty() && !args.scenario.empty()) {
    std::cerr << "wingman plan: give either --start/--goal or --scenario\n";
    return kExitBadInput;
  }
  planner::PlanCommandOptions o;
  try {
    o.map = std::make_shared<const planner::VoxelMap>(planner::LoadMap(config.map));
  } catch (const planner::MapError& e) {
    std::cerr << "wingman plan: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (const int status = PlanEndpoints(args, config, &o); status != kExitOk) return status;
  o.map_spec = config.map.spec;
  o.planner = config.planner;
  o.repeat = args.repeat;
  const planner::PlanCommandSummary s = planner::RunPlanCommand(o);
  if (!args.svg.empty()) {
    std::ofstream out(args.svg);
    out << planner::PlanCommandSvg(o, s);
    if (!out) {
      std::cerr << "wingman plan: cannot write " << args.svg << "\n";
      return kExitFailure;
    }
  }
  if (args.json) {
    std::cout << planner::PlanCommandJson(o, s).dump() << "\n";
  } else {
    PrintPlan(args, o, s);
  }
  return s.ok && s.collision_free ? kExitOk : kExitFailure;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<PlanArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--map", args->map, "map spec (default map.spec): city:seed=S | boxes:FILE | octomap:FILE.bt | raw:FILE");
  cmd.add_option("--start", args->start, "start x,y,z in cell coordinates (with --goal)");
  cmd.add_option("--goal", args->goal, "goal x,y,z in cell coordinates (with --start)");
  cmd.add_option("--scenario", args->scenario, "plan a generated scenario's slave: near-start | middle | near-goal");
  cmd.add_option("--seed", args->seed, "seed (default: config seed)")->each([args](const std::string&) { args->seed_set = true; });
  cmd.add_flag("--no-smooth", args->no_smooth, "skip the Ceres smoothing");
  cmd.add_option("--repeat", args->repeat, "plan N times; times are medians")->check(CLI::Range(1, 100000));
  cmd.add_flag("--json", args->json, "print one JSON object");
  cmd.add_option("--svg", args->svg, "write a top and side view SVG to FILE");
  return [args] { return RunPlan(*args); };
}

}  // namespace

WINGMAN_COMMAND(plan, "plan", "plan an FM² path (and smooth it) on a map; timings, checks, SVG", 20, Setup);

}  // namespace wingman::app
