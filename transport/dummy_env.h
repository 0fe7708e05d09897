// A trivial deterministic environment for the transport tests and benchmarks (EnvPool's dummy
// env): a point on a line [0, 1] moves by (a - (A-1)/2) * step per action; reaching 1 is the goal
// (+1, terminal), reaching 0 is a "collision" (-1, terminal), max_steps is a timeout (truncated).
// Observations: [x, t / max_steps, then obs_dim - 2 linear features of x]. Each env has
// its own RNG seeded from seed + env id for its start point.
#pragma once

#include <random>

#include "transport/vector_env.h"

namespace wingman::transport {

struct DummyEnvOptions {
  int num_envs = 8;
  int obs_dim = 14;
  int num_actions = 5;
  int max_steps = 50;
  double step = 0.05;
  uint64_t seed = 1;
};

class DummyEnv final : public VectorEnv {
 public:
  explicit DummyEnv(const DummyEnvOptions& options);
  int num_envs() const override { return o_.num_envs; }
  int obs_dim() const override { return o_.obs_dim; }
  int num_actions() const override { return o_.num_actions; }
  void Reset(float* obs) override;
  void Step(const int32_t* actions, float* obs, float* next_obs, float* reward, uint8_t* terminal,
            uint8_t* truncated, std::vector<EpisodeEnd>* ended) override;

 private:
  void ResetOne(int e);
  void Observe(int e, float* out) const;

  DummyEnvOptions o_;
  std::vector<std::mt19937_64> rngs_;
  std::vector<double> x_;
  std::vector<int> t_;
  std::vector<float> returns_;
};

}  // namespace wingman::transport
