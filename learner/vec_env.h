// The environment contract the in-process trainer and the evaluator need: E environments
// stepped at once with auto-reset (EnvPool style). worker::EnvBatch provides it through a thin
// adapter (app/learner_env.h); the learner tests provide a tiny MDP. The learner library does
// not depend on the worker library.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace wingman::learner {

// Episode outcomes, in the order of worker::Outcome (the adapter checks it at compile time).
inline constexpr int kNumOutcomes = 6;
inline constexpr std::array<const char*, kNumOutcomes> kOutcomeNames = {
    "none", "goal", "collision_building", "collision_master", "out_of_map", "timeout"};
inline constexpr int kOutcomeGoal = 1;

struct EpisodeEnd {
  int env = 0;
  int outcome = 0;            // index into kOutcomeNames
  float episode_return = 0;   // sum of rewards
  uint32_t length = 0;        // steps
  float min_separation = -1;  // smallest distance to a master, cells (< 0: not reported)
};

class VecEnv {
 public:
  virtual ~VecEnv() = default;
  virtual int num_envs() const = 0;
  virtual int obs_dim() const = 0;
  virtual int num_actions() const = 0;
  virtual void Reset() = 0;
  // actions: [E]. After it, reward/terminal/truncated describe this step; an environment whose
  // episode ended was reset, so obs() holds its new first observation and next_obs(e) the s'.
  virtual void Step(std::span<const int32_t> actions) = 0;
  virtual const float* obs() const = 0;           // [E, obs_dim] = column-major [obs_dim, E]
  virtual const float* next_obs(int e) const = 0; // [obs_dim]: s' of env e's last transition
  virtual const float* reward() const = 0;        // [E]
  virtual const uint8_t* terminal() const = 0;    // [E] ended in a terminal state: no bootstrap
  virtual const uint8_t* truncated() const = 0;   // [E] cut by the step limit: bootstrap
  // Appends the episodes that ended in the last Step.
  virtual void TakeEnded(std::vector<EpisodeEnd>* out) = 0;
};

}  // namespace wingman::learner
