#include "planner/plan_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "planner/path.h"
#include "planner/svg.h"

namespace wingman::planner {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double MsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

nlohmann::json JsonPoint(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

PlanCommandSummary RunPlanCommand(const PlanCommandOptions& options) {
  const PlannerOptions& po = options.planner;
  const int repeat = std::max(1, options.repeat);
  std::vector<double> vel, arr, pth, smo, tot;
  PlanCommandSummary s;
  std::shared_ptr<const ScalarField> clearance;
  // One planner, as in a worker: its buffers are reused, but SetMap drops W and T, so every
  // repeat computes both waves and the descent again (nothing cached between repeats).
  Fm2Planner fm2(po.fm2);
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlanSummary ms = fm2.SetMap(options.map);
    s.plan = ms.ok() ? fm2.Plan(options.start, options.goal) : PlanResult{ms, {}};
    s.plan.summary.velocity_ms = ms.velocity_ms;
    double smooth_ms = 0.0;
    if (s.plan.summary.ok() && po.smoothing) {
      const auto s0 = std::chrono::steady_clock::now();
      s.smooth = SmoothPath(s.plan.path, *fm2.clearance(), po.smooth);
      smooth_ms = MsSince(s0);
    }
    const double total = MsSince(t0);
    vel.push_back(s.plan.summary.velocity_ms);
    arr.push_back(s.plan.summary.arrival_ms);
    pth.push_back(s.plan.summary.path_ms);
    smo.push_back(smooth_ms);
    tot.push_back(total);
    clearance = fm2.clearance();
    if (!s.plan.summary.ok()) break;
  }
  s.ok = s.plan.summary.ok();
  s.smoothed = s.ok && po.smoothing && s.smooth.summary.ok();
  s.raw = s.ok ? Resample(s.plan.path, po.smooth.spacing) : Path{};
  s.final_path = s.smoothed ? s.smooth.path : s.raw;
  s.length = Length(s.final_path);
  s.min_clearance = s.ok && clearance ? MinClearance(*clearance, s.final_path) : 0.0;
  s.collision_free = s.ok && CollisionFree(*options.map, s.final_path);
  s.curvature_raw = SummedSquaredCurvature(s.raw);
  s.curvature_smoothed = s.smoothed ? SummedSquaredCurvature(s.smooth.path) : s.curvature_raw;
  s.repeats = tot.size();
  s.velocity_ms = Median(vel);
  s.arrival_ms = Median(arr);
  s.path_ms = Median(pth);
  s.smooth_ms = Median(smo);
  s.total_ms = Median(tot);
  return s;
}

std::string PlanCommandSvg(const PlanCommandOptions& options, const PlanCommandSummary& summary) {
  const std::optional<Scenario>& scenario = options.scenario;
  std::vector<SvgLayer> layers;
  std::vector<SvgMarker> markers;
  if (scenario) layers.push_back({scenario->masters.front().path, "#d62728", "master FM² path", false, 2.0});
  if (summary.ok) layers.push_back({summary.plan.path, "#7f7f7f", "slave FM² path (raw)", true, 1.5});
  if (summary.smoothed) layers.push_back({summary.smooth.path, "#1f77b4", "slave smoothed (Ceres)", false, 2.0});
  markers.push_back({options.start, "#2ca02c", "start " + FormatPoint(options.start)});
  markers.push_back({options.goal, "#ffbf00", "goal " + FormatPoint(options.goal)});
  if (scenario) {
    markers.push_back({scenario->conflict_point, "#d62728", "conflict (" + options.scenario_name + ")"});
  }
  const std::string title = options.map_spec + ": " + options.map->Describe() +
                            (scenario ? ", scenario " + options.scenario_name : "");
  return RenderSvg(*options.map, layers, markers, title);
}

nlohmann::json PlanCommandJson(const PlanCommandOptions& options, const PlanCommandSummary& s) {
  nlohmann::json j;
  j["status"] = ToString(s.plan.summary.status);
  j["message"] = s.plan.summary.message;
  j["map"] = options.map_spec;
  j["cells"] = options.map->cells();
  j["start"] = JsonPoint(options.start);
  j["goal"] = JsonPoint(options.goal);
  if (options.scenario) j["scenario"] = options.scenario_name;
  j["repeat"] = static_cast<int>(s.repeats);
  j["velocity_ms"] = s.velocity_ms;
  j["arrival_ms"] = s.arrival_ms;
  j["path_ms"] = s.path_ms;
  j["smooth_ms"] = s.smooth_ms;
  j["total_ms"] = s.total_ms;
  j["points"] = s.final_path.size();
  j["length"] = s.length;
  j["min_clearance"] = s.min_clearance;
  j["collision_free"] = s.collision_free;
  j["curvature_raw"] = s.curvature_raw;
  j["curvature_smoothed"] = s.curvature_smoothed;
  j["smoothing"] = options.planner.smoothing ? (s.ok ? ToString(s.smooth.summary.status) : "none") : "off";
  return j;
}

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

std::string FormatPoint(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f, %.1f)", p.x(), p.y(), p.z());
  return buf;
}

}  // namespace wingman::planner
