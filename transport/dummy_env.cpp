#include "transport/dummy_env.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace wingman::transport {
namespace {

constexpr std::array<const char*, 4> kDummyOutcomeNames = {"none", "goal", "collision_building",
                                                           "timeout"};

}  // namespace

std::span<const char* const> DummyEnv::outcome_names() const { return kDummyOutcomeNames; }

DummyEnv::DummyEnv(const DummyEnvOptions& options) : o_(options) {
  if (o_.num_envs < 1 || o_.obs_dim < 2 || o_.num_actions < 1 || o_.max_steps < 1) {
    throw std::invalid_argument(
        "DummyEnv: need num_envs >= 1, obs_dim >= 2, num_actions >= 1, "
        "max_steps >= 1, got " +
        std::to_string(o_.num_envs) + ", " + std::to_string(o_.obs_dim) + ", " +
        std::to_string(o_.num_actions) + ", " + std::to_string(o_.max_steps));
  }
  for (int e = 0; e < o_.num_envs; ++e) rngs_.emplace_back(o_.seed + e);
  x_.assign(o_.num_envs, 0.5);
  t_.assign(o_.num_envs, 0);
  returns_.assign(o_.num_envs, 0.f);
  obs_.assign(static_cast<size_t>(o_.num_envs) * o_.obs_dim, 0.f);
  next_obs_.assign(obs_.size(), 0.f);
  reward_.assign(o_.num_envs, 0.f);
  terminal_.assign(o_.num_envs, 0);
  truncated_.assign(o_.num_envs, 0);
}

void DummyEnv::ResetOne(int e) {
  x_[e] = std::uniform_real_distribution<double>(0.3, 0.7)(rngs_[e]);
  t_[e] = 0;
  returns_[e] = 0;
}

void DummyEnv::Observe(int e, float* out) const {
  out[0] = static_cast<float>(x_[e]);
  out[1] = static_cast<float>(t_[e]) / o_.max_steps;
  const float x = static_cast<float>(x_[e]);
  for (int i = 2; i < o_.obs_dim; ++i) out[i] = x * (0.1f * i) - 0.5f;
}

void DummyEnv::Reset() {
  for (int e = 0; e < o_.num_envs; ++e) {
    ResetOne(e);
    Observe(e, obs_.data() + static_cast<size_t>(e) * o_.obs_dim);
  }
  std::fill(reward_.begin(), reward_.end(), 0.f);
  std::fill(terminal_.begin(), terminal_.end(), 0);
  std::fill(truncated_.begin(), truncated_.end(), 0);
}

void DummyEnv::Step(std::span<const int32_t> actions) {
  if (static_cast<int>(actions.size()) != o_.num_envs) {
    throw std::invalid_argument("DummyEnv::Step: got " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(o_.num_envs) + " environments");
  }
  const double centre = 0.5 * (o_.num_actions - 1);
  for (int e = 0; e < o_.num_envs; ++e) {
    x_[e] += (actions[e] - centre) * o_.step;
    ++t_[e];
    const bool goal = x_[e] >= 1.0, crash = x_[e] <= 0.0, timeout = t_[e] >= o_.max_steps;
    reward_[e] = goal ? 1.f : crash ? -1.f : -0.01f;
    terminal_[e] = goal || crash;
    truncated_[e] = !terminal_[e] && timeout;
    returns_[e] += reward_[e];
    const size_t row = static_cast<size_t>(e) * o_.obs_dim;
    Observe(e, next_obs_.data() + row);
    if (terminal_[e] || truncated_[e]) {
      EpisodeEnd end;
      end.env = e;
      end.outcome = goal ? kGoal : crash ? kCollision : kTimeout;
      end.success = goal;
      end.scenario = "dummy";
      end.episode_return = returns_[e];
      end.length = static_cast<uint32_t>(t_[e]);
      end.min_separation = 0;
      end.path = {static_cast<float>(x_[e]), 0.f, 0.f};
      ended_.push_back(std::move(end));
      ResetOne(e);
    }
    Observe(e, obs_.data() + row);
  }
}

void DummyEnv::TakeEnded(std::vector<EpisodeEnd>* out) {
  for (EpisodeEnd& end : ended_) out->push_back(std::move(end));
  ended_.clear();
}

}  // namespace wingman::transport
