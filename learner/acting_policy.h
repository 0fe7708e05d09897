// The acting contract of every greedy evaluation and of the DQN workers: a deterministic policy
// for E environments, obs [E, obs_dim] -> actions [E], told where episodes end so that a recurrent
// policy can zero its state there. The greedy policies of both network families implement it
// here; report/ adds the scripted baselines and checkpoint loading (report/evaluation.h),
// transport/ adds Load(weights) for the workers (transport/actor_learner.h) and python/ a
// callable. learner/evaluation.h flies any of them on a VecEnv.
#pragma once

#include <cstdint>
#include <string>

#include "common/vec_env.h"
#include "learner/nn/actor_critic.h"
#include "learner/nn/network.h"

namespace wingman::learner {

class ActingPolicy {
 public:
  virtual ~ActingPolicy() = default;
  virtual int obs_dim() const = 0;
  virtual int num_actions() const = 0;
  virtual std::string architecture() const = 0;  // a checkpoint's architecture, or a name
  // obs: [E, obs_dim] row-major (= column-major [obs_dim, E]) -> actions: [E]
  virtual void Act(const float* obs, int num_envs, int32_t* actions) = 0;
  // Env `env`'s episode ended (or is about to begin): a recurrent policy zeroes its state there.
  virtual void EndEpisode(int env) { (void)env; }
  // Called with the environments before an evaluation's first Act: a policy that acts from their
  // state rather than from the observation (report's scripted baselines) keeps them.
  virtual void Bind(VecEnv& env) { (void)env; }
};

// argmax_a Q(s, a), ties to the lowest index.
class GreedyQPolicy final : public ActingPolicy {
 public:
  explicit GreedyQPolicy(nn::NetworkSpec spec) : net_(std::move(spec)) {}
  explicit GreedyQPolicy(const nn::QNetwork& net) : net_(net) {}  // copies the parameters
  nn::QNetwork& net() { return net_; }
  int obs_dim() const override { return net_.spec().obs_dim; }
  int num_actions() const override { return net_.spec().num_actions; }
  std::string architecture() const override { return net_.spec().ToString(); }
  void Act(const float* obs, int num_envs, int32_t* actions) override;

 private:
  nn::QNetwork net_;
};

// argmax_a pi(a|s) (ties to the lowest index), the LSTM state carried across steps and zeroed
// where an episode ends.
class GreedyActorCriticPolicy final : public ActingPolicy {
 public:
  // The recurrent state is sized for num_envs: Act throws std::invalid_argument for another count.
  GreedyActorCriticPolicy(const nn::ActorCritic& net, int num_envs);
  int obs_dim() const override { return net_.spec().obs_dim; }
  int num_actions() const override { return net_.spec().num_actions; }
  std::string architecture() const override { return net_.spec().ToString(); }
  void Act(const float* obs, int num_envs, int32_t* actions) override;
  void EndEpisode(int env) override;
  void Reset();  // zeroes every env's state

 private:
  nn::ActorCritic net_;
  int envs_;
  nn::MatrixXf state_;  // [S, E]
};

}  // namespace wingman::learner
