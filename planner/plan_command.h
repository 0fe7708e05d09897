// `wingman plan`'s job: FM² (and Ceres smoothing) from a start to a goal on a map, repeated and
// timed, the checks of the final path (length, clearance, collisions, curvature), its SVG views
// and its JSON record. Times are medians over the repeats; nothing is cached between repeats.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "planner/fm2.h"
#include "planner/planner_options.h"
#include "planner/scenario.h"
#include "planner/smoother.h"
#include "planner/voxel_map.h"

namespace wingman::planner {

struct PlanCommandOptions {
  std::shared_ptr<const VoxelMap> map;
  std::string map_spec;  // how the map was given (map.spec): the SVG title and the JSON
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();
  // The generated scenario whose slave is planned (start and goal are its own); its master's
  // path and the conflict point are drawn in the SVG.
  std::optional<Scenario> scenario;
  std::string scenario_name;  // its conflict place: near-start | middle | near-goal
  PlannerOptions planner;
  int repeat = 1;  // full plans (both waves, descent, smoothing); at least one
};

struct PlanCommandSummary {
  PlanResult plan;      // the last repeat's FM² plan
  SmoothResult smooth;  // the last repeat's smoothing (when planned and smoothing is on)
  bool ok = false;        // FM² found a path
  bool smoothed = false;  // and the smoothing returned a usable path
  Path raw;               // the FM² path resampled at planner.smooth.spacing
  Path final_path;        // the smoothed path, or the raw one
  double length = 0, min_clearance = 0;
  bool collision_free = false;
  double curvature_raw = 0, curvature_smoothed = 0;
  size_t repeats = 0;  // repeats run (the first failing plan ends them)
  // Medians over the repeats, ms.
  double velocity_ms = 0, arrival_ms = 0, path_ms = 0, smooth_ms = 0, total_ms = 0;
};

PlanCommandSummary RunPlanCommand(const PlanCommandOptions& options);

// The top and side views: the master's path (with a scenario), the raw and smoothed slave paths,
// start, goal and conflict point.
std::string PlanCommandSvg(const PlanCommandOptions& options, const PlanCommandSummary& summary);

// The `wingman plan --json` object.
nlohmann::json PlanCommandJson(const PlanCommandOptions& options, const PlanCommandSummary& summary);

// "x,y,z" (three finite numbers); false if the text is anything else.
bool ParsePoint(const std::string& text, Eigen::Vector3d* p);
// "(x, y, z)" with one decimal.
std::string FormatPoint(const Eigen::Vector3d& p);

}  // namespace wingman::planner
