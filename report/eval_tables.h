// The tables `wingman eval` prints: a checkpoint's evaluation on one set (report/evaluation.h) and
// one test tier with its baselines and 95% intervals (report/tiers.h).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>

namespace wingman::report {

// Outcome counts per conflict place and overall, mean return, separation and path length, from
// the object EvaluateCheckpoint returns.
void PrintEvalTable(const nlohmann::json& j, std::FILE* out = stdout);
// Success rate, 95% interval and the baselines per part, overall and per place, from one object
// EvaluateCheckpointTiers returns.
void PrintTierTable(const nlohmann::json& t, std::FILE* out = stdout);

}  // namespace wingman::report
