// The whole Wingman configuration tree: one section per module. Every sub-command resolves the
// same tree, so `wingman <cmd> --print-config` shows every key with its documentation.
// Modules own their Options structs (with Visit); this file only assembles them. It is
// header-only: a library that includes it needs the other libraries' headers, not their code.
#pragma once

#include <cstdint>
#include <string>

#include "common/config.h"
#include "planner/planner_options.h"
#include "planner/scenario_generator.h"
#include "worker/env_options.h"
#include "learner/a3c.h"
#include "learner/learner_state.h"
#include "learner/ppo.h"
#include "learner/trainer.h"
#include "dashboard/dashboard_options.h"
#include "launch/launch_options.h"
#include "report/report_options.h"
#include "transport/transport.h"

namespace wingman {

struct RunOptions {
  std::string dir = "runs";  // parent folder of run folders
  std::string name;          // run folder name; empty = <command>-<date>-<time>
  std::string log_level = "info";
  bool tensorboard = true;  // metrics records also as TensorBoard scalars (common/tensorboard.h)
  template <class V>
  void Visit(V& v) {
    v.Field("dir", dir, "parent folder of the run folders");
    v.Field("name", name, "run folder name (empty: <command>-<date>-<time>)");
    v.Choice("log_level", log_level, "log level", {"trace", "debug", "info", "warn", "error"});
    v.Field("tensorboard", tensorboard,
            "also write the metrics as a TensorBoard event file under <run>/tensorboard/");
  }
};

struct AppConfig {
  uint64_t seed = 1;  // master seed; every component derives its own seed from it
  RunOptions run;
  planner::MapOptions map;            // planner: the map (city, boxes, OctoMap, raw)
  planner::PlannerOptions planner;    // planner: FM² and Ceres smoothing
  planner::ScenarioOptions scenarios; // planner: training / held-out scenarios
  worker::EnvOptions env;             // worker: the UAV avoidance environment
  worker::TrainingVariation randomize;  // worker: what training varies on top of env
  learner::nn::NetworkOptions network;      // learner: the Q-network (fig. 6.3 preset)
  learner::DqnOptions dqn;                  // learner: DQN family (table 4.1)
  learner::ReplayOptions replay;            // learner: experience replay
  learner::ExplorationOptions explore;      // learner: epsilon-greedy schedule (eq. 6.8, Ape-X)
  learner::TrainOptions train;              // learner: `wingman train` loop
  learner::EvalOptions eval;                // learner: greedy evaluation (`wingman eval`)
  learner::CheckpointOptions checkpoint;    // learner: training-state checkpoints, --resume
  learner::A3cOptions a3c;                  // learner: A3C / A2C (eq. 4.4)
  learner::PpoOptions ppo;                  // learner: PPO (eq. 4.8)
  dashboard::DashboardOptions dashboard;    // `wingman dashboard`: HTTP server, liveness, curves
  transport::TransportOptions transport;  // transport: DDS (or in-process) between the processes
  launch::LaunchOptions launch;           // `wingman launch`: learner + N worker processes
  report::ReportConfig report;            // `wingman report`: output folder, title
  report::CompareOptions compare;         // `wingman compare`: algorithms x seeds x sweep

  template <class V>
  void Visit(V& v) {
    v.Field("seed", seed, "master seed: every RNG derives from it (seed + component id)");
    v.Section("run", run);
    v.Section("map", map);
    v.Section("planner", planner);
    v.Section("scenarios", scenarios);
    v.Section("env", env);
    v.Section("randomize", randomize);
    v.Section("network", network);
    v.Section("dqn", dqn);
    v.Section("replay", replay);
    v.Section("explore", explore);
    v.Section("train", train);
    v.Section("eval", eval);
    v.Section("checkpoint", checkpoint);
    v.Section("a3c", a3c);
    v.Section("ppo", ppo);
    v.Section("dashboard", dashboard);
    v.Section("transport", transport);
    v.Section("launch", launch);
    v.Section("report", report);
    v.Section("compare", compare);
  }
};

// The scenario options with the map's city defaults and the planner's FM² and smoothing options.
inline planner::ScenarioOptions ScenarioOptionsOf(const AppConfig& config) {
  planner::ScenarioOptions options = config.scenarios;
  options.Use(config.map, config.planner.fm2, config.planner.smooth);
  return options;
}

}  // namespace wingman
