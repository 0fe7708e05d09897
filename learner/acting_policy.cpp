#include "learner/acting_policy.h"

#include <stdexcept>

namespace wingman::learner {

void GreedyQPolicy::Act(const float* obs, int num_envs, int32_t* actions) {
  net_.GreedyActions(Eigen::Map<const nn::MatrixXf>(obs, obs_dim(), num_envs),  // [obs_dim, E]
                     std::span<int32_t>(actions, static_cast<size_t>(num_envs)));
}

GreedyActorCriticPolicy::GreedyActorCriticPolicy(const nn::ActorCritic& net, int num_envs)
    : net_(net), envs_(num_envs), state_(nn::MatrixXf::Zero(net.state_dim(), num_envs)) {}

void GreedyActorCriticPolicy::Act(const float* obs, int num_envs, int32_t* actions) {
  // The state holds envs_ columns: another count would read and write past it.
  if (num_envs != envs_) {
    throw std::invalid_argument("GreedyActorCriticPolicy: made for " + std::to_string(envs_) +
                                " environments, asked to act for " + std::to_string(num_envs));
  }
  net_.Forward(Eigen::Map<const nn::MatrixXf>(obs, obs_dim(), envs_), 1, nullptr, state_);
  state_ = net_.final_state();  // [S, E]
  for (int e = 0; e < envs_; ++e) {
    Eigen::Index best = 0;
    net_.logits().col(e).maxCoeff(&best);  // ties to the lowest index
    actions[e] = static_cast<int32_t>(best);
  }
}

void GreedyActorCriticPolicy::EndEpisode(int env) {
  if (state_.rows() > 0) state_.col(env).setZero();
}

void GreedyActorCriticPolicy::Reset() { state_.setZero(); }

}  // namespace wingman::learner
