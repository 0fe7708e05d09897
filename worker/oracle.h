// An oracle for one episode: a beam search over the five actions that knows the masters' motion
// of this episode (their speed factors and timing, as drawn at the reset) and looks for a flight
// from the env's current state to the goal that touches no building and keeps the separation
// from every master. It uses UavEnv::Transition, so its flights obey exactly the rules Step
// applies.
//
// Search: layer t holds the states (s, h) reachable after t steps without an ending; a state is
// kept once per cell of a (cell x cell) grid over (s, h), and at most `beam` states per layer,
// those with the most progress s first (ties: nearer the path's height). The search is a lower
// bound on avoidability: a flight it finds exists (it is replayed by Step in the tests); a
// scenario it does not solve may still have a flight on a finer grid.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "planner/scenario.h"
#include "worker/env_batch.h"
#include "worker/env_options.h"
#include "worker/prepared_scenario.h"
#include "worker/uav_env.h"

namespace wingman::worker {

struct OracleOptions {
  float cell = 0.25f;  // grid of the duplicate test over (s, h), in cells
  int beam = 2048;     // states kept per layer
  bool IsValid(std::string* error) const;
};

struct OracleSummary {
  bool solved = false;
  std::vector<int> actions;  // a flight to the goal from the state searched from (if solved)
  int64_t expanded = 0;      // transitions evaluated
};

// Searches from the env's current episode state (after Reset, before the episode ended).
// Throws std::logic_error if the episode has ended or not begun, std::invalid_argument for
// invalid options.
OracleSummary SolveEpisode(const UavEnv& env, const OracleOptions& options = {});

}  // namespace wingman::worker

namespace wingman::worker {

// Flies the oracle's flights in a batch: at the first step of each env's episode it searches
// (SolveEpisode) and then replays the flight; where the search found none it flies the avoider.
class OracleActor {
 public:
  explicit OracleActor(OracleOptions options = {}) : options_(options) {}
  // One action per env of the batch, actions: [E].
  void Act(EnvBatch& batch, std::span<int32_t> actions);
  int64_t searched() const { return searched_; }
  int64_t solved() const { return solved_; }

 private:
  struct Plan {
    const PreparedScenario* scenario = nullptr;
    int first_step = -1;
    std::vector<int> actions;
    bool solved = false;
  };
  OracleOptions options_;
  std::vector<Plan> plans_;  // [E]
  int64_t searched_ = 0, solved_ = 0;
};

}  // namespace wingman::worker

namespace wingman::worker {

// Which scenarios a flight to the goal exists for at all: the oracle searches each under `env`
// with the per-episode variation turned off (masters at their nominal speed and timing, exact
// sensing). Evaluation sets keep only those: an encounter that no flight survives measures
// nothing about a policy.
struct AvoidableSummary {
  int64_t checked = 0, rejected = 0;
  int64_t expanded = 0;  // oracle transitions
  double seconds = 0;
};
inline constexpr OracleOptions kAvoidableCheck{0.5f, 256};
std::vector<planner::Scenario> KeepAvoidable(std::vector<planner::Scenario> scenarios, EnvOptions env,
                                             AvoidableSummary* summary = nullptr,
                                             const OracleOptions& options = kAvoidableCheck);

}  // namespace wingman::worker
