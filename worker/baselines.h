// Scripted baselines that bound the task from both sides: `straight` flies the global
// path without avoiding (theta = 0 always) and must collide in most conflict scenarios;
// `avoider` climbs or dives to the nearest safe offset when a master comes near, then returns to
// the path's height, and must reach the goal in most. `random` picks uniformly with each env's own
// RNG. The avoider is privileged: it reads the environment's state (the masters' future positions),
// not the observation; it is a yardstick, not a policy to learn from.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "worker/env_batch.h"
#include "worker/uav_env.h"

namespace wingman::worker {

enum class Baseline { kRandom, kStraight, kAvoider };
// "random" | "straight" | "avoider"; false for anything else.
bool ParseBaseline(const std::string& text, Baseline* baseline);

struct AvoiderOptions {
  int lookahead = 12;        // steps predicted ahead, flying level at the current offset
  float margin = 1.0f;       // cells of margin on top of master_separation
  float escape_step = 0.5f;  // escape offsets tried: h +- escape_step, h +- 2 escape_step, ...
  float escape_max = 6.0f;   // ... up to h +- escape_max (cells)
};

int StraightAction();
int RandomAction(UavEnv& env);
int AvoiderAction(const UavEnv& env, const AvoiderOptions& options = {});

// Writes one action per env of the batch, actions: [E].
void BaselineActions(Baseline baseline, EnvBatch& batch, std::span<int32_t> actions,
                     const AvoiderOptions& options = {});

}  // namespace wingman::worker
