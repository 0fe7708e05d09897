// Tiny environments for the on-policy tests (EnvPool's dummy-environment idea): fast, exactly
// solvable, and built so that memory matters or not.
//
// CueEnv: an episode is `length` steps. At step 0 the observation shows a cue c in {-1, +1};
// at the last step the agent must answer: action 0 for c = -1, action 4 for c = +1 (reward +1,
// outcome "right", a success; any other action -1, "wrong"); other steps give 0. Observation
// [cue or 0, is_last_step, t / length].
//   visible = true:  the cue is shown at every step (a feed-forward policy can solve it);
//   visible = false: only at step 0 -- a memoryless policy cannot beat 50 % correct answers.
#pragma once

#include <algorithm>
#include <array>
#include <random>
#include <span>
#include <vector>

#include "learner/acting_policy.h"
#include "learner/rollout.h"

namespace wingman::learner::testing {

class CueEnv final : public VecEnv {
 public:
  enum Outcome { kNone = 0, kRight, kWrong };

  CueEnv(int num_envs, int length, bool visible, uint64_t seed)
      : envs_(num_envs),
        length_(length),
        visible_(visible),
        rng_(seed),
        obs_(3 * num_envs),
        reward_(num_envs),
        terminal_(num_envs),
        truncated_(num_envs),
        next_(3 * num_envs),
        cue_(num_envs),
        t_(num_envs) {}
  int num_envs() const override { return envs_; }
  int obs_dim() const override { return 3; }
  int num_actions() const override { return 5; }
  std::span<const char* const> outcome_names() const override {
    static constexpr std::array<const char*, 3> kNames = {"none", "right", "wrong"};
    return kNames;
  }
  void Reset() override {
    for (int e = 0; e < envs_; ++e) Begin(e);
  }
  void Step(std::span<const int32_t> actions) override {
    for (int e = 0; e < envs_; ++e) {
      terminal_[e] = 0;
      truncated_[e] = 0;
      reward_[e] = 0.0f;
      if (t_[e] == length_ - 1) {
        const int want = cue_[e] < 0 ? 0 : 4;
        const bool right = actions[e] == want;
        reward_[e] = right ? 1.0f : -1.0f;
        terminal_[e] = 1;
        ++episodes_;
        correct_ += right;
        EpisodeEnd end;
        end.env = e;
        end.outcome = right ? kRight : kWrong;
        end.success = right;
        end.episode_return = reward_[e];
        end.length = static_cast<uint32_t>(length_);
        ended_.push_back(std::move(end));
        std::copy_n(obs_.begin() + 3 * e, 3, next_.begin() + 3 * e);
        Begin(e);
      } else {
        ++t_[e];
        Write(e);
        std::copy_n(obs_.begin() + 3 * e, 3, next_.begin() + 3 * e);
      }
    }
  }
  const float* obs() const override { return obs_.data(); }
  const float* next_obs(int e) const override { return next_.data() + 3 * e; }
  void TakeEnded(std::vector<EpisodeEnd>* out) override {
    out->insert(out->end(), ended_.begin(), ended_.end());
    ended_.clear();
  }
  const float* reward() const override { return reward_.data(); }
  const uint8_t* terminal() const override { return terminal_.data(); }
  const uint8_t* truncated() const override { return truncated_.data(); }

  uint64_t episodes() const { return episodes_; }
  uint64_t correct() const { return correct_; }

 private:
  void Begin(int e) {
    cue_[e] = std::bernoulli_distribution(0.5)(rng_) ? 1.0f : -1.0f;
    t_[e] = 0;
    Write(e);
  }
  void Write(int e) {
    obs_[3 * e] = (visible_ || t_[e] == 0) ? cue_[e] : 0.0f;
    obs_[3 * e + 1] = t_[e] == length_ - 1 ? 1.0f : 0.0f;
    obs_[3 * e + 2] = static_cast<float>(t_[e]) / length_;
  }
  int envs_, length_;
  bool visible_;
  std::mt19937_64 rng_;
  std::vector<float> obs_, reward_;
  std::vector<uint8_t> terminal_, truncated_;
  std::vector<float> next_, cue_;
  std::vector<EpisodeEnd> ended_;
  std::vector<int> t_;
  uint64_t episodes_ = 0, correct_ = 0;
};

// Share of correct answers of the greedy policy over `episodes` fresh episodes.
inline double GreedyCueAccuracy(const nn::ActorCritic& net, int length, bool visible, int episodes,
                                uint64_t seed) {
  const int E = 16;
  CueEnv env(E, length, visible, seed);
  GreedyActorCriticPolicy policy(net, E);
  env.Reset();
  std::vector<int32_t> actions(E);
  while (env.episodes() < static_cast<uint64_t>(episodes)) {
    policy.Act(env.obs(), E, actions.data());
    env.Step(actions);
    for (int e = 0; e < E; ++e) {
      if (env.terminal()[e]) policy.EndEpisode(e);
    }
  }
  return static_cast<double>(env.correct()) / static_cast<double>(env.episodes());
}

}  // namespace wingman::learner::testing
