// The whole Wingman configuration tree: one section per module. Every sub-command resolves the
// same tree, so `wingman <cmd> --print-config` shows every key with its documentation.
// Modules own their Options structs (with Visit); this file only assembles them.
#pragma once

#include <cstdint>
#include <string>

#include "common/config.h"
#include "planner/planner_options.h"
#include "planner/scenario_generator.h"

namespace wingman {

struct RunOptions {
  std::string dir = "runs";  // parent folder of run folders
  std::string name;          // run folder name; empty = <command>-<date>-<time>
  std::string log_level = "info";
  template <class V>
  void Visit(V& v) {
    v.Field("dir", dir, "parent folder of the run folders");
    v.Field("name", name, "run folder name (empty: <command>-<date>-<time>)");
    v.Choice("log_level", log_level, "log level", {"trace", "debug", "info", "warn", "error"});
  }
};

struct AppConfig {
  uint64_t seed = 1;  // master seed; every component derives its own seed from it
  RunOptions run;
  planner::MapOptions map;            // planner: the map (city, boxes, OctoMap, raw)
  planner::PlannerOptions planner;    // planner: FM² and Ceres smoothing
  planner::ScenarioOptions scenarios; // planner: training / held-out scenarios

  template <class V>
  void Visit(V& v) {
    v.Field("seed", seed, "master seed: every RNG derives from it (seed + component id)");
    v.Section("run", run);
    v.Section("map", map);
    v.Section("planner", planner);
    v.Section("scenarios", scenarios);
  }
};

// The scenario options with the map's city defaults and the planner's FM² and smoothing options.
inline planner::ScenarioOptions ScenarioOptionsOf(const AppConfig& config) {
  planner::ScenarioOptions options = config.scenarios;
  options.Use(config.map, config.planner.fm2, config.planner.smooth);
  return options;
}

}  // namespace wingman
