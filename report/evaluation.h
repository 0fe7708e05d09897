// Held-out evaluation with the extras of the report (thesis section 6.3): the greedy policy of a
// checkpoint flies a fixed scenario set once per scenario (env e of E flies scenarios e, e + E,
// ...), and besides the outcome counts the evaluator keeps, per episode, the flown path, so that
//
//   path_length_ratio = length(flown path) / length(smoothed FM² path), over goal episodes
//   min_separation    = the smallest distance to a master over all episodes (and its mean)
//   per place         = outcome counts for near-start / middle / near-goal conflicts
//   examples          = one flown path per conflict place (the first goal episode, else the first),
//                       with the master's path and the FM² paths (figures 6.9, 6.10)
//
// Sets (`wingman eval --set`): held-out (the 1000 held-out starts on the training maps),
// unseen-maps (scenarios on held-out maps), near-start | middle | near-goal (the held-out starts
// of that conflict place).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learner/acting_policy.h"
#include "planner/scenario.h"
#include "planner/scenario_generator.h"
#include "worker/env_batch.h"
#include "worker/env_options.h"
#include "worker/episode.h"

namespace wingman::report {

// A scripted baseline (worker/baselines.h) or the oracle (worker/oracle.h) as an acting policy:
// "straight" | "avoider" | "random" | "oracle". It acts from the state of the worker::EnvBatch it
// is bound to (learner::ActingPolicy::Bind), not from the observation. Throws
// std::invalid_argument for another name.
std::unique_ptr<learner::ActingPolicy> MakeBaselinePolicy(const std::string& name, int obs_dim);

// The greedy policy of a checkpoint file: a Q network ("mlp-v1 ...": argmax_a Q) or an
// actor-critic ("ac-v1 ...": argmax_a pi, LSTM state carried). Throws
// learner::nn::CheckpointError for a bad file, std::invalid_argument for an unknown architecture.
std::unique_ptr<learner::ActingPolicy> LoadPolicy(const std::filesystem::path& checkpoint,
                                                  int num_envs);

// The checkpoint a run folder's evaluation uses: checkpoints/final.wnet (or final.ckpt) if
// present, else the newest *.wnet / *.ckpt in checkpoints/. Empty path when there is none.
std::filesystem::path FindCheckpoint(const std::filesystem::path& run_dir);
// The checkpoint the test tiers of a run fly: checkpoints/best.wnet (the best periodic validation
// evaluation, learner/best_checkpoint.h) when the run has one, else FindCheckpoint.
std::filesystem::path TierCheckpoint(const std::filesystem::path& run_dir);

inline const std::vector<std::string>& EvalSetNames() {
  static const std::vector<std::string> names = {"validation", "held-out", "unseen-maps", "near-start",
                                                 "middle", "near-goal"};
  return names;
}

// The scenarios of a named set (EvalSetNames()); throws std::invalid_argument for another name.
std::vector<planner::Scenario> ScenariosOfSet(planner::ScenarioLibrary& library,
                                              const std::string& set);

struct EpisodeTrace {
  size_t scenario = 0;        // index into the evaluated scenarios
  worker::Outcome outcome = worker::Outcome::kNone;
  float episode_return = 0;
  uint32_t length = 0;
  float min_separation = 0;
  double flown_length = 0;    // of the recorded path
  double planned_length = 0;  // of the scenario's smoothed FM² path
  planner::Path path;         // flown positions
};

struct EvalReport {
  std::string set;
  int64_t episodes = 0;
  worker::OutcomeCounts counts;
  std::array<worker::OutcomeCounts, 3> by_place;  // near-start, middle, near-goal
  double mean_return = 0;
  double min_separation = -1, mean_min_separation = -1;
  // Over goal episodes (-1: none reached the goal): mean of flown / smoothed FM² length, and the
  // mean lengths themselves (cells).
  double path_length_ratio = -1, mean_flown_length = -1, mean_planned_length = -1;
  std::vector<EpisodeTrace> episodes_flown;
  // The `wingman eval --json` object: episodes, goal, collision_building, collision_master,
  // out_of_map, timeout, success_rate, mean_return, min_separation, mean_min_separation,
  // path_length_ratio, path_length, fm2_path_length (null when no episode reached the goal),
  // by_place {...}, examples [...] (with the example paths).
  nlohmann::json ToJson(const std::vector<planner::Scenario>& scenarios) const;
  // One example per conflict place (near-start, middle, near-goal): the first goal episode, else
  // the first episode of that place; null where the set has none.
  std::array<const EpisodeTrace*, 3> PickExamples(const std::vector<planner::Scenario>& scenarios) const;
};

// Evaluates `checkpoint` on `set` and writes <out_dir>/<set>.json (the ToJson object) and
// <out_dir>/<set>-<place>.svg (the examples); an empty out_dir writes nothing. Returns the JSON.
struct EvalRequest {
  std::filesystem::path checkpoint;
  std::string set = "held-out";
  int64_t episodes = 1000;
  int envs = 50;
  uint64_t seed = 1;  // the scenario library's seed (the run's master seed)
  planner::ScenarioOptions scenarios;  // with Use() applied
  worker::EnvOptions env;
};
nlohmann::json EvaluateCheckpoint(const EvalRequest& request, const std::filesystem::path& out_dir);
// The same with a library already built (its held-out scenarios are generated once per seed).
nlohmann::json EvaluateCheckpoint(const EvalRequest& request, planner::ScenarioLibrary& library,
                                  const std::filesystem::path& out_dir);

// Flies `episodes` episodes (at most scenarios.size(): each scenario once) with `num_envs`
// environments, through learner::Evaluate. Throws std::invalid_argument when the policy does not
// fit the environment.
EvalReport EvaluateScenarios(learner::ActingPolicy& policy,
                             const std::vector<planner::Scenario>& scenarios,
                             worker::EnvOptions env_options, int64_t episodes, int num_envs,
                             uint64_t seed, const std::string& set_name);

// The figure of one example (planner/svg.h): map, master path, smoothed and raw FM² paths, the
// flown path.
std::string RenderExampleSvg(const planner::Scenario& scenario, const EpisodeTrace& trace,
                             const std::string& title);

}  // namespace wingman::report
