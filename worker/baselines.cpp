#include "worker/baselines.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace wingman::worker {
namespace {

constexpr int kDown45 = 0, kDown25 = 1, kUp25 = 3, kUp45 = 4;

// Smallest separation from the masters over the next `k` steps, flying level at offset h.
float Threat(const UavEnv& env, float h, int k) {
  const float v = static_cast<float>(env.scenarios().options().speed);
  const float length = env.scenario().slave.length();
  float worst = std::numeric_limits<float>::infinity();
  for (int i = 1; i <= k; ++i) {
    const float s = std::min(env.arclength() + i * v, length);
    worst = std::min(worst, env.Separation(env.SlaveAt(s, h), env.step() + i));
  }
  return worst;
}

// True if flying level at offset h stays in the map and out of buildings for `k` steps.
bool Clear(const UavEnv& env, float h, int k) {
  const float v = static_cast<float>(env.scenarios().options().speed);
  const float length = env.scenario().slave.length();
  for (int i = 0; i <= k; ++i) {
    if (env.Blocked(env.SlaveAt(std::min(env.arclength() + i * v, length), h))) return false;
  }
  return true;
}

}  // namespace

bool ParseBaseline(const std::string& text, Baseline* baseline) {
  Baseline b;
  if (text == "random")
    b = Baseline::kRandom;
  else if (text == "straight")
    b = Baseline::kStraight;
  else if (text == "avoider")
    b = Baseline::kAvoider;
  else
    return false;
  if (baseline) *baseline = b;
  return true;
}

int StraightAction() { return kActionLevel; }

int RandomAction(UavEnv& env) { return env.rng().Int(0, kNumActions - 1); }

int AvoiderAction(const UavEnv& env, const AvoiderOptions& o) {
  const EnvOptions& eo = env.scenarios().options();
  const float safe = static_cast<float>(eo.master_separation) + o.margin;
  const float v = static_cast<float>(eo.speed);
  const float h = env.offset();
  if (Threat(env, h, o.lookahead) < safe) {
    // Escape up or down, whichever leaves more room and stays clear of buildings and the map.
    const float up = h + o.escape, down = h - o.escape;
    const float ninf = -std::numeric_limits<float>::infinity();
    const float up_score = Clear(env, up, o.lookahead) ? Threat(env, up, o.lookahead) : ninf;
    const float down_score = Clear(env, down, o.lookahead) ? Threat(env, down, o.lookahead) : ninf;
    return up_score >= down_score ? kUp45 : kDown45;
  }
  // No threat: return towards the path's height with the step that lands closest to it.
  const float sin25 = v * std::sin(25.0f * 3.14159265f / 180.0f);
  const float sin45 = v * std::sin(45.0f * 3.14159265f / 180.0f);
  if (std::abs(h) < 0.5f * sin25) return kActionLevel;
  int best = kActionLevel;
  float best_gap = std::abs(h);
  const int candidates[2] = {h > 0 ? kDown45 : kUp45, h > 0 ? kDown25 : kUp25};
  const float moves[2] = {h > 0 ? -sin45 : sin45, h > 0 ? -sin25 : sin25};
  for (int c = 0; c < 2; ++c) {
    const float gap = std::abs(h + moves[c]);
    if (gap < best_gap) {
      best_gap = gap;
      best = candidates[c];
    }
  }
  const float next_h =
      h + (best == kDown45 || best == kUp45 ? (h > 0 ? -sin45 : sin45) : (h > 0 ? -sin25 : sin25));
  if (best != kActionLevel &&
      (Threat(env, next_h, o.lookahead) < safe || !Clear(env, next_h, o.lookahead))) {
    return kActionLevel;  // not yet safe to return: hold the height
  }
  return best;
}

void BaselineActions(Baseline baseline, EnvBatch& batch, std::span<int32_t> actions,
                     const AvoiderOptions& options) {
  if (static_cast<int>(actions.size()) != batch.num_envs()) {
    throw std::invalid_argument("BaselineActions: " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(batch.num_envs()) + " envs");
  }
  for (int e = 0; e < batch.num_envs(); ++e) {
    switch (baseline) {
      case Baseline::kRandom:
        actions[e] = RandomAction(batch.env(e));
        break;
      case Baseline::kStraight:
        actions[e] = StraightAction();
        break;
      case Baseline::kAvoider:
        actions[e] = AvoiderAction(batch.env(e), options);
        break;
    }
  }
}

}  // namespace wingman::worker
