// `wingman plan`: FM² planning (and Ceres smoothing) on a map, timed, with an optional SVG.
//
//   wingman plan [--map SPEC] [--start x,y,z --goal x,y,z | --scenario near-start|middle|near-goal]
//                [--seed S] [--no-smooth] [--repeat N] [--json] [--svg FILE]
//
// Without --start/--goal it plans the slave of a generated scenario (default: middle), so the
// master's path is drawn too. Times are medians over --repeat full plans (both waves, descent,
// smoothing: nothing cached between repeats). Exit status: 0 planned, 1 no path, 2 bad input.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "app/command.h"
#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/path.h"
#include "planner/scenario_generator.h"
#include "planner/smoother.h"
#include "planner/svg.h"

namespace wingman::app {
namespace {

using planner::Path;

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

bool ParsePoint(const std::string& text, Eigen::Vector3d* p) {
  std::stringstream ss(text);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= 3) return false;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) return false;
    (*p)[n++] = v;
  }
  return n == 3;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string Fmt(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f, %.1f)", p.x(), p.y(), p.z());
  return buf;
}

nlohmann::json JsonPoint(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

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
  std::shared_ptr<const planner::VoxelMap> map;
  try {
    map = std::make_shared<const planner::VoxelMap>(planner::LoadMap(config.map));
  } catch (const planner::MapError& e) {
    std::cerr << "wingman plan: " << e.what() << "\n";
    return kExitBadInput;
  }
  Eigen::Vector3d start, goal;
  std::optional<planner::Scenario> scenario;
  std::string scenario_name;
  if (!args.start.empty()) {
    if (!ParsePoint(args.start, &start)) {
      std::cerr << "wingman plan: --start '" << args.start << "' is not x,y,z\n";
      return kExitBadInput;
    }
    if (!ParsePoint(args.goal, &goal)) {
      std::cerr << "wingman plan: --goal '" << args.goal << "' is not x,y,z\n";
      return kExitBadInput;
    }
  } else {
    scenario_name = args.scenario.empty() ? "middle" : args.scenario;
    planner::ConflictPlace place;
    if (!planner::ParseConflictPlace(scenario_name, &place)) {
      std::cerr << "wingman plan: --scenario '" << scenario_name << "' is not near-start, middle or near-goal\n";
      return kExitBadInput;
    }
    planner::ScenarioOptions so = ScenarioOptionsOf(config);
    try {
      auto list = planner::GenerateScenarios(config.map.spec, place, 1, so, config.seed);
      scenario = std::move(list.front());
    } catch (const planner::ScenarioError& e) {
      std::cerr << "wingman plan: " << e.what() << "\n";
      return kExitFailure;
    }
    start = scenario->start;
    goal = scenario->goal;
  }

  const int repeat = std::max(1, args.repeat);
  std::vector<double> vel, arr, pth, smo, tot;
  planner::PlanResult plan;
  planner::SmoothResult smooth;
  std::shared_ptr<const planner::ScalarField> clearance;
  // One planner, as in a worker: its buffers are reused, but SetMap drops W and T, so every
  // repeat computes both waves and the descent again (nothing cached between repeats).
  planner::Fm2Planner fm2(config.planner.fm2);
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const planner::PlanSummary ms = fm2.SetMap(map);
    plan = ms.ok() ? fm2.Plan(start, goal) : planner::PlanResult{ms, {}};
    plan.summary.velocity_ms = ms.velocity_ms;
    double smooth_ms = 0.0;
    if (plan.summary.ok() && config.planner.smoothing) {
      const auto s0 = std::chrono::steady_clock::now();
      smooth = planner::SmoothPath(plan.path, *fm2.clearance(), config.planner.smooth);
      smooth_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
    }
    const double total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    vel.push_back(plan.summary.velocity_ms);
    arr.push_back(plan.summary.arrival_ms);
    pth.push_back(plan.summary.path_ms);
    smo.push_back(smooth_ms);
    tot.push_back(total);
    clearance = fm2.clearance();
    if (!plan.summary.ok()) break;
  }
  const bool ok = plan.summary.ok();
  const bool smoothed = ok && config.planner.smoothing && smooth.summary.ok();
  const Path raw = ok ? planner::Resample(plan.path, config.planner.smooth.spacing) : Path{};
  const Path& final_path = smoothed ? smooth.path : raw;
  const double length = planner::Length(final_path);
  const double min_clear = ok && clearance ? planner::MinClearance(*clearance, final_path) : 0.0;
  const bool collision_free = ok && planner::CollisionFree(*map, final_path);
  const double curv_raw = planner::SummedSquaredCurvature(raw);
  const double curv_smooth = smoothed ? planner::SummedSquaredCurvature(smooth.path) : curv_raw;

  if (!args.svg.empty()) {
    std::vector<planner::SvgLayer> layers;
    std::vector<planner::SvgMarker> markers;
    if (scenario) layers.push_back({scenario->masters.front().path, "#d62728", "master FM² path", false, 2.0});
    if (ok) layers.push_back({plan.path, "#7f7f7f", "slave FM² path (raw)", true, 1.5});
    if (smoothed) layers.push_back({smooth.path, "#1f77b4", "slave smoothed (Ceres)", false, 2.0});
    markers.push_back({start, "#2ca02c", "start " + Fmt(start)});
    markers.push_back({goal, "#ffbf00", "goal " + Fmt(goal)});
    if (scenario) markers.push_back({scenario->conflict_point, "#d62728", "conflict (" + scenario_name + ")"});
    const std::string title = config.map.spec + ": " + map->Describe() + (scenario ? ", scenario " + scenario_name : "");
    std::ofstream out(args.svg);
    out << planner::RenderSvg(*map, layers, markers, title);
    if (!out) {
      std::cerr << "wingman plan: cannot write " << args.svg << "\n";
      return kExitFailure;
    }
  }

  if (args.json) {
    nlohmann::json j;
    j["status"] = planner::ToString(plan.summary.status);
    j["message"] = plan.summary.message;
    j["map"] = config.map.spec;
    j["cells"] = map->cells();
    j["start"] = JsonPoint(start);
    j["goal"] = JsonPoint(goal);
    if (scenario) j["scenario"] = scenario_name;
    j["repeat"] = static_cast<int>(tot.size());
    j["velocity_ms"] = Median(vel);
    j["arrival_ms"] = Median(arr);
    j["path_ms"] = Median(pth);
    j["smooth_ms"] = Median(smo);
    j["total_ms"] = Median(tot);
    j["points"] = final_path.size();
    j["length"] = length;
    j["min_clearance"] = min_clear;
    j["collision_free"] = collision_free;
    j["curvature_raw"] = curv_raw;
    j["curvature_smoothed"] = curv_smooth;
    j["smoothing"] = config.planner.smoothing ? (ok ? planner::ToString(smooth.summary.status) : "none") : "off";
    std::cout << j.dump() << "\n";
  } else {
    std::printf("map        %s (%s)\n", config.map.spec.c_str(), map->Describe().c_str());
    std::printf("start      %s  goal %s%s\n", Fmt(start).c_str(), Fmt(goal).c_str(),
                scenario ? ("  scenario " + scenario_name).c_str() : "");
    std::printf("status     %s: %s\n", planner::ToString(plan.summary.status), plan.summary.message.c_str());
    std::printf("timing     velocity %.2f ms, arrival %.2f ms, path %.3f ms, smooth %.2f ms, total %.2f ms (median of %zu)\n",
                Median(vel), Median(arr), Median(pth), Median(smo), Median(tot), tot.size());
    if (ok) {
      std::printf("path       %zu points, length %.1f cells (%.1f m), min clearance %.2f cells, %s\n",
                  final_path.size(), length, length * map->cell_size(), min_clear,
                  collision_free ? "collision-free" : "IN COLLISION");
      std::printf("curvature  summed squared %.3f raw -> %.3f %s\n", curv_raw, curv_smooth,
                  smoothed ? ("smoothed (" + std::string(planner::ToString(smooth.summary.status)) + ")").c_str()
                           : "(not smoothed)");
    }
    if (!args.svg.empty()) std::printf("svg        %s\n", args.svg.c_str());
  }
  return ok && collision_free ? kExitOk : kExitFailure;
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
