// A tiny MDP for learning tests: a corridor of n cells, E copies stepped at once (learner::VecEnv).
// Actions: 0 = left, 1 = stay, 2 = right. Observation: (x / (n - 1), 1 - x / (n - 1)).
// Reaching the right end: +1, terminal ("goal"); stepping off the left end: -1, terminal
// ("out_of_map"); every other step -0.01; after max_steps: truncated ("timeout").
// Training starts are the even cells, held-out starts the odd cells (disjoint, like the UAV task).
#pragma once

#include <random>
#include <vector>

#include "learner/vec_env.h"

namespace wingman::learner::testing {

class ChainEnv final : public VecEnv {
 public:
  ChainEnv(int num_envs, int length, bool held_out, uint64_t seed, int max_steps = 40)
      : n_(length), max_steps_(max_steps), held_out_(held_out), rng_(seed),
        x_(num_envs), t_(num_envs), ret_(num_envs), obs_(2 * num_envs), next_(2 * num_envs),
        reward_(num_envs), terminal_(num_envs), truncated_(num_envs) {}

  int num_envs() const override { return static_cast<int>(x_.size()); }
  int obs_dim() const override { return 2; }
  int num_actions() const override { return 3; }
  void Reset() override {
    for (int e = 0; e < num_envs(); ++e) Begin(e);
  }
  void Step(std::span<const int32_t> actions) override {
    ended_.clear();
    for (int e = 0; e < num_envs(); ++e) {
      x_[e] += actions[e] - 1;
      ++t_[e];
      int outcome = 0;
      if (x_[e] >= n_ - 1) {
        reward_[e] = 1.0f, outcome = kOutcomeGoal;
      } else if (x_[e] < 0) {
        reward_[e] = -1.0f, outcome = 4;  // out_of_map
      } else {
        reward_[e] = -0.01f;
        if (t_[e] >= max_steps_) outcome = 5;  // timeout
      }
      ret_[e] += reward_[e];
      Write(e, &next_);
      Write(e, &obs_);
      terminal_[e] = outcome != 0 && outcome != 5;
      truncated_[e] = outcome == 5;
      if (outcome != 0) {
        ended_.push_back({e, outcome, ret_[e], static_cast<uint32_t>(t_[e]), -1.0f});
        Begin(e);
      }
    }
  }
  const float* obs() const override { return obs_.data(); }
  const float* next_obs(int e) const override { return next_.data() + 2 * e; }
  const float* reward() const override { return reward_.data(); }
  const uint8_t* terminal() const override { return terminal_.data(); }
  const uint8_t* truncated() const override { return truncated_.data(); }
  void TakeEnded(std::vector<EpisodeEnd>* out) override {
    out->insert(out->end(), ended_.begin(), ended_.end());
  }

 private:
  void Begin(int e) {
    // Starts in the left half: even cells for training, odd cells held out.
    std::uniform_int_distribution<int> pick(0, (n_ / 2 - 1) / 2);
    x_[e] = 2 * pick(rng_) + (held_out_ ? 1 : 0);
    t_[e] = 0;
    ret_[e] = 0;
    Write(e, &obs_);
  }
  void Write(int e, std::vector<float>* out) const {
    const float u = static_cast<float>(std::max(0, std::min(x_[e], n_ - 1))) / float(n_ - 1);
    (*out)[2 * e] = u;
    (*out)[2 * e + 1] = 1.0f - u;
  }
  int n_, max_steps_;
  bool held_out_;
  std::mt19937_64 rng_;
  std::vector<int> x_, t_;
  std::vector<float> ret_, obs_, next_, reward_;
  std::vector<uint8_t> terminal_, truncated_;
  std::vector<EpisodeEnd> ended_;
};

}  // namespace wingman::learner::testing
