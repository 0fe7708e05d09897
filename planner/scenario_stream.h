// The training stream (scenarios.mode = stream): an endless sequence of fresh training cities,
// each with new master paths, goals and starts, so that a long run never flies the same
// situation twice and cannot pass by remembering where a few masters fly.
//
// City k of stream s (s: one per worker process) is StreamCitySpec(seed, s, k): a city seed in
// [1, kReservedCitySeeds) (validation and test cities lie above) and style `mixed` (planner/maps.h:
// nine styles, three sizes up to 140 x 140 x 40). On it, stream_setups_per_place setups per
// conflict place, starts_per_setup starts each (one FM² wave serves a setup's starts), and each
// scenario gets 1, 2, 3, ... masters drawn from masters_weights. A city the generator cannot fill
// (ScenarioError) is replaced by the next seed of the same index, so the sequence stays
// deterministic.
#pragma once

#include <cstdint>
#include <vector>

#include "planner/scenario.h"
#include "planner/scenario_generator.h"

namespace wingman::planner {

// All places of one map: per_place scenarios of each (masters_weights as GenerateScenarios).
std::vector<Scenario> GenerateOnMap(const std::string& map_spec, const ScenarioOptions& options,
                                    uint64_t seed, ScenarioSet set, int per_place,
                                    const std::vector<double>& masters_weights = {});

// City `index` of stream `stream`; thread-safe (each call builds its own planner).
std::vector<Scenario> PlanStreamCity(const ScenarioOptions& options, uint64_t seed, uint64_t stream,
                                     uint64_t index);

}  // namespace wingman::planner
