// A tiny MDP for learning tests: a corridor of n cells, E copies stepped at once (wingman::VecEnv).
// Actions: 0 = left, 1 = stay, 2 = right. Observation: (x / (n - 1), 1 - x / (n - 1)).
// Reaching the right end: +1, terminal ("goal", a success); stepping off the left end: -1,
// terminal ("fell_off"); every other step -0.01; after max_steps: truncated ("timeout").
// Training starts are the even cells, held-out starts the odd cells (disjoint, like the UAV task).
#pragma once

#include <array>
#include <random>
#include <vector>

#include "common/vec_env.h"

namespace wingman::learner::testing {

class ChainEnv final : public VecEnv {
 public:
  enum Outcome { kNone = 0, kGoal, kFellOff, kTimeout };

  ChainEnv(int num_envs, int length, bool held_out, uint64_t seed, int max_steps = 40)
      : n_(length), max_steps_(max_steps), held_out_(held_out), rng_(seed),
        x_(num_envs), t_(num_envs), ret_(num_envs), obs_(2 * num_envs), next_(2 * num_envs),
        reward_(num_envs), terminal_(num_envs), truncated_(num_envs) {}

  int num_envs() const override { return static_cast<int>(x_.size()); }
  int obs_dim() const override { return 2; }
  int num_actions() const override { return 3; }
  std::span<const char* const> outcome_names() const override {
    static constexpr std::array<const char*, 4> kNames = {"none", "goal", "fell_off", "timeout"};
    return kNames;
  }
  void Reset() override {
    for (int e = 0; e < num_envs(); ++e) Begin(e);
  }
  void Step(std::span<const int32_t> actions) override {
    for (int e = 0; e < num_envs(); ++e) {
      x_[e] += actions[e] - 1;
      ++t_[e];
      Outcome outcome = kNone;
      if (x_[e] >= n_ - 1) {
        reward_[e] = 1.0f, outcome = kGoal;
      } else if (x_[e] < 0) {
        reward_[e] = -1.0f, outcome = kFellOff;
      } else {
        reward_[e] = -0.01f;
        if (t_[e] >= max_steps_) outcome = kTimeout;
      }
      ret_[e] += reward_[e];
      Write(e, &next_);
      Write(e, &obs_);
      terminal_[e] = outcome == kGoal || outcome == kFellOff;
      truncated_[e] = outcome == kTimeout;
      if (outcome != kNone) {
        EpisodeEnd end;
        end.env = e;
        end.outcome = outcome;
        end.success = outcome == kGoal;
        end.episode_return = ret_[e];
        end.length = static_cast<uint32_t>(t_[e]);
        ended_.push_back(std::move(end));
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
    ended_.clear();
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
