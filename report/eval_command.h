// `wingman eval`'s job: flies the greedy policy of a checkpoint (a Q network or an actor-critic)
// once over each scenario of an evaluation set (report/evaluation.h) and prints the outcome
// counts as a table, or as one JSON object: episodes, goal, collision_building, collision_master,
// out_of_map, timeout, success_rate, mean_return, min_separation, mean_min_separation,
// path_length, fm2_path_length, path_length_ratio (flown against the smoothed FM² path, over goal
// episodes), by_place, set, checkpoint, architecture, examples (one flight per conflict place,
// without the path points). With an output folder it also writes OUT/<SET>.json (with the
// example paths) and OUT/<SET>-<place>.svg. A tier request flies test tiers instead
// (report/tiers.h), one table or JSON object per tier.
//
// Sets: validation, held-out (the held-out starts on the training maps), unseen-maps (scenarios
// on the held-out maps), near-start | middle | near-goal (the held-out starts of one place).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "common/app_config.h"

namespace wingman::report {

// What `wingman eval` takes from its arguments before the config is resolved.
struct EvalSelection {
  std::string set;                     // the named evaluation set; empty: the config's eval.set
  std::vector<std::string> overrides;  // the --set values that are config overrides (key=value)
  std::string config_file;             // --config, else the checkpoint's run folder's config.yaml
};

// Checks that the checkpoint is a file and picks the set from `scenarios` and the bare names
// among `sets` (a --set value without '=' that names a set is one, so that `--set held-out`
// works). A checkpoint inside a run folder (RUN/checkpoints/x.wnet) is evaluated with that run's
// config.yaml unless `config_file` is given, so that the environment matches the training one.
// Throws ConfigError: no checkpoint, an unknown set, two different sets.
EvalSelection SelectEval(const std::string& checkpoint, const std::string& scenarios,
                         const std::string& config_file, const std::vector<std::string>& sets);

// The set flown when none is named: eval.set's held-out counterpart (validation, unseen-maps for
// held_out_maps, else held-out). Throws ConfigError for eval.set = train.
std::string DefaultEvalSet(const AppConfig& config);

struct EvalCommandRequest {
  AppConfig config;  // resolved; config.eval.episodes and .envs are used
  std::string checkpoint;
  std::string set;                // SelectEval's; empty: DefaultEvalSet
  std::string tier;               // T1 .. T8 | all: the test tiers instead of a set
  std::vector<std::string> maps;  // map specs added to tier T4
  std::filesystem::path out;      // empty: nothing written
  bool json = false;              // JSON objects instead of tables
  bool oracle = false;            // tiers: also fly the oracle baseline
};

struct EvalCommandSummary {
  nlohmann::json eval;                // the set's evaluation (with its example paths)
  std::vector<nlohmann::json> tiers;  // the tiers' results
};

// Flies the tiers or the set and prints the results to stdout (notes and progress to stderr).
// Throws ConfigError on bad input: a set and a tier, --map without a tier, an unknown tier, a
// checkpoint that cannot be read or does not fit the environment.
EvalCommandSummary RunEvalCommand(const EvalCommandRequest& request);

}  // namespace wingman::report
