#include "learner/exploration.h"

#include <cmath>
#include <stdexcept>

namespace wingman::learner {

double ApexEpsilon(int i, int n, double base, double alpha) {
  if (n < 1 || i < 0 || i >= n) {
    throw std::invalid_argument("ApexEpsilon: actor " + std::to_string(i) + " of " + std::to_string(n));
  }
  if (n == 1) return base;
  return std::pow(base, 1.0 + alpha * double(i) / double(n - 1));
}

EpsilonGreedyAgent::EpsilonGreedyAgent(const nn::NetworkSpec& spec, uint64_t seed)
    : net_(spec), rng_(seed) {}

void EpsilonGreedyAgent::SetParameters(std::span<const float> flat, uint64_t version) {
  net_.SetParameters(flat);
  version_ = version;
}

void EpsilonGreedyAgent::Act(const nn::ConstMatRef& obs, std::span<const float> epsilon,
                             std::span<int32_t> actions) {
  if (epsilon.size() != actions.size()) {
    throw std::invalid_argument("Act: " + std::to_string(epsilon.size()) + " epsilons for " +
                                std::to_string(actions.size()) + " actions");
  }
  net_.GreedyActions(obs, actions);  // argmax_a Q(s_j, a)   [B]
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::uniform_int_distribution<int32_t> random_action(0, net_.spec().num_actions - 1);
  for (size_t j = 0; j < actions.size(); ++j) {
    if (u(rng_) < epsilon[j]) actions[j] = random_action(rng_);
  }
}

}  // namespace wingman::learner
