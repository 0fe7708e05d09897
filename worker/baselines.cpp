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
  const int k = o.lookahead;
  if (Threat(env, h, k) < safe) {
    // Escape to the nearest offset (up first on a tie) from which flying on level is safe and
    // clear of buildings and the map's bounds; if there is none, to the one with the most room.
    float target = h, most_room = -std::numeric_limits<float>::infinity();
    bool found = false;
    for (float d = o.escape_step; d <= o.escape_max + 1e-3f && !found; d += o.escape_step) {
      for (float cand : {h + d, h - d}) {
        if (!Clear(env, cand, k)) continue;
        const float room = Threat(env, cand, k);
        if (room >= safe) {
          target = cand;
          found = true;
          break;
        }
        if (room > most_room) {
          most_room = room;
          target = cand;
        }
      }
    }
    return target >= h ? kUp45 : kDown45;
  }
  // No threat: step back towards the path's height (the step that lands closest to it), if
  // flying on at that height stays safe; else hold.
  const float sign = h > 0 ? -1.0f : 1.0f;
  const float moves[2] = {v * std::sin(45.0f * 3.14159265f / 180.0f),
                          v * std::sin(25.0f * 3.14159265f / 180.0f)};
  const int actions[2] = {h > 0 ? kDown45 : kUp45, h > 0 ? kDown25 : kUp25};
  int best = kActionLevel;
  float best_h = h;
  for (int c = 0; c < 2; ++c) {
    const float next = h + sign * moves[c];
    if (std::abs(next) < std::abs(best_h)) {
      best_h = next;
      best = actions[c];
    }
  }
  if (best != kActionLevel && (Threat(env, best_h, k) < safe || !Clear(env, best_h, k))) {
    return kActionLevel;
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
