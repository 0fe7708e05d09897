// A trivial deterministic environment for the transport tests and benchmarks (EnvPool's dummy
// env): a point on a line [0, 1] moves by (a - (A-1)/2) * step per action; reaching 1 is the goal
// (+1, terminal, a success), reaching 0 is a "collision" (-1, terminal), max_steps is a timeout
// (truncated). Observations: [x, t / max_steps, then obs_dim - 2 linear features of x]. Each env
// has its own RNG seeded from seed + env id for its start point.
#pragma once

#include <random>

#include "common/vec_env.h"

namespace wingman::transport {

struct DummyEnvOptions {
  int num_envs = 8;
  int obs_dim = 14;
  int num_actions = 5;
  int max_steps = 50;
  double step = 0.05;
  uint64_t seed = 1;
};

class DummyEnv final : public VecEnv {
 public:
  // The outcome codes, named as the UAV env names them so that summaries read alike.
  enum Outcome { kNone = 0, kGoal, kCollision, kTimeout };

  explicit DummyEnv(const DummyEnvOptions& options);
  int num_envs() const override { return o_.num_envs; }
  int obs_dim() const override { return o_.obs_dim; }
  int num_actions() const override { return o_.num_actions; }
  // none, goal, collision_building (reached 0), timeout
  std::span<const char* const> outcome_names() const override;
  void Reset() override;
  void Step(std::span<const int32_t> actions) override;
  const float* obs() const override { return obs_.data(); }
  const float* next_obs(int e) const override {
    return next_obs_.data() + static_cast<size_t>(e) * o_.obs_dim;
  }
  const float* reward() const override { return reward_.data(); }
  const uint8_t* terminal() const override { return terminal_.data(); }
  const uint8_t* truncated() const override { return truncated_.data(); }
  void TakeEnded(std::vector<EpisodeEnd>* out) override;

 private:
  void ResetOne(int e);
  void Observe(int e, float* out) const;

  DummyEnvOptions o_;
  std::vector<std::mt19937_64> rngs_;
  std::vector<double> x_;
  std::vector<int> t_;
  std::vector<float> returns_;
  std::vector<float> obs_, next_obs_, reward_;  // [E, obs_dim], [E, obs_dim], [E]
  std::vector<uint8_t> terminal_, truncated_;   // [E]
  std::vector<EpisodeEnd> ended_;
};

}  // namespace wingman::transport
