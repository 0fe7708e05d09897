// How an episode ended and what is kept of it: the worker publishes it (EpisodeSummaryMessage),
// the dashboard and the report count it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/messages.h"
#include "planner/scenario.h"

namespace wingman::worker {

enum class Outcome : uint8_t {
  kNone = 0,           // still flying
  kGoal,               // within goal_radius of the goal: terminal, +r_goal
  kCollisionBuilding,  // clearance below building_radius or inside an occupied cell: terminal
  kCollisionMaster,    // closer than master_separation to a master: terminal
  kOutOfMap,           // left the map's box: terminal
  kTimeout,            // step limit reached: truncated (not terminal)
};
inline constexpr int kNumOutcomes = 6;

const char* ToString(Outcome outcome);  // "goal", "collision_building", ... ("none" for kNone)
// The names of all outcomes, indexed by Outcome: EnvBatch's VecEnv::outcome_names().
std::span<const char* const> OutcomeNames();
inline bool IsTerminal(Outcome o) { return o != Outcome::kNone && o != Outcome::kTimeout; }

struct EpisodeRecord {
  int env = 0;  // the environment of its EnvBatch that flew it
  Outcome outcome = Outcome::kNone;
  float episode_return = 0.0f;  // sum of rewards
  uint32_t length = 0;          // steps
  float min_separation = 0.0f;  // smallest distance to a master (path mode: to a master path)
  size_t scenario_index = 0;    // in the env's EnvScenarios
  std::string scenario;         // the scenario's name (map id / place / index)
  planner::ConflictPlace place = planner::ConflictPlace::kMiddle;
  std::shared_ptr<const planner::Scenario> source;  // the scenario flown (its paths)
  std::vector<float> path;  // [n, 3] flown positions, every path_record_every-th step + last
};

// Outcome counts indexed by Outcome.
struct OutcomeCounts {
  std::array<uint64_t, kNumOutcomes> n{};
  void Add(Outcome o) { ++n[static_cast<int>(o)]; }
  uint64_t operator[](Outcome o) const { return n[static_cast<int>(o)]; }
  uint64_t episodes() const;
};

EpisodeSummaryMessage ToMessage(const EpisodeRecord& record, const std::string& run_id,
                                uint32_t worker_id, uint64_t policy_version, uint64_t env_steps);

}  // namespace wingman::worker
