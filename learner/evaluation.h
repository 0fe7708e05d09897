// Greedy evaluation: one evaluator for every acting policy (learner/acting_policy.h) on every
// environment (common/vec_env.h). The trainers' periodic and final evaluations, the learner
// services', report/'s scenario sets and test tiers and `wingman play` all fly through Evaluate;
// report/ collects its traces, per-place counts and paths with the per-episode observer.
//
// Counting rule: env e of E plays its first ceil((episodes - e) / E) episodes and the rest are
// ignored, so an environment that cycles through a set (env e: e, e + E, ...) flies each of the
// set's first `episodes` starts exactly once, whatever E is.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/vec_env.h"
#include "learner/acting_policy.h"

namespace wingman::learner {

// Finished episodes per outcome code, under the environment's names (VecEnv::outcome_names).
struct OutcomeTally {
  std::vector<std::string> names;  // [K] names[0]: "not ended"
  std::vector<int64_t> counts;     // [K] episodes per outcome code
  OutcomeTally() = default;
  explicit OutcomeTally(std::span<const char* const> outcome_names);
  // Throws std::out_of_range for a code the environment did not name.
  void Add(int outcome);
  // {name: episodes} for codes 1 .. K - 1.
  nlohmann::json ToJson() const;
};

struct EvalResult {
  int64_t episodes = 0;
  int64_t successes = 0;  // episodes with EpisodeEnd::success
  OutcomeTally outcomes;
  double mean_return = 0;
  double min_separation = -1;  // smallest over the episodes (< 0: not reported)
  double success_rate() const { return episodes ? double(successes) / episodes : 0; }
  // {"episodes", one count per outcome name (the UAV env: "goal", "collision_building",
  //  "collision_master", "out_of_map", "timeout"), "success_rate", "mean_return",
  //  ["min_separation"]}
  nlohmann::json ToJson() const;
};

// Sees each counted episode as it ends. `episode` numbers it in the evaluation: env e's k-th
// counted episode is e + k E, in [0, episodes) (with a cycling environment: the start it flew).
using EpisodeObserver = std::function<void(const EpisodeEnd& end, int64_t episode)>;

// Resets `env` and flies `policy` until `episodes` episodes are counted (the rule above).
// Throws std::invalid_argument when the policy does not fit the environment or episodes < 1.
EvalResult Evaluate(ActingPolicy& policy, VecEnv& env, int64_t episodes,
                    const EpisodeObserver& observer = {});

}  // namespace wingman::learner
