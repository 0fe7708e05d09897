// Exploration schedules for epsilon-greedy acting.
//   episode_decay (thesis eq. 6.8): at the end of each episode eps <- max(eps_min, eps (1 - beta)),
//     from eps_start = 1 down to eps_min = 0.05 (the thesis tried beta = 0.0050, 0.0055, 0.0057).
//   apex (Horgan et al. 2018): actor i of N keeps a fixed eps_i = base^(1 + alpha i / (N - 1)),
//     base = 0.4, alpha = 7 (a single actor uses base).
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "learner/nn/network.h"

namespace wingman::learner {

struct ExplorationOptions {
  std::string schedule = "episode_decay";  // episode_decay | apex
  double epsilon_start = 1.0;              // eq. 6.8: initial epsilon
  double epsilon_decay = 0.0055;           // eq. 6.8: beta, per finished episode
  double epsilon_min = 0.05;               // eq. 6.8: floor
  double apex_base = 0.4;                  // Ape-X: eps_i = base^(1 + alpha i / (N - 1))
  double apex_alpha = 7.0;                 // Ape-X exponent spread
  double demo_fraction = 0.0;              // share of episodes the env's teacher flies
  template <class V>
  void Visit(V& v) {
    v.Choice("schedule", schedule,
             "episode_decay: eps <- eps (1 - beta) per episode (eq. 6.8); apex: fixed per actor",
             {"episode_decay", "apex"});
    v.Field("epsilon_start", epsilon_start, "initial epsilon (episode_decay)", 0.0, 1.0);
    v.Field("epsilon_decay", epsilon_decay, "beta of eq. 6.8, per finished episode", 0.0, 1.0);
    v.Field("epsilon_min", epsilon_min, "epsilon floor (thesis: 0.05)", 0.0, 1.0);
    v.Field("apex_base", apex_base, "Ape-X epsilon base (0.4)", 0.0, 1.0);
    v.Field("apex_alpha", apex_alpha, "Ape-X epsilon exponent spread (7)", 0.0, 100.0);
    v.Field("demo_fraction", demo_fraction,
            "share of the training episodes flown by the environment's teacher (the oracle, which "
            "knows the masters' motion) instead of epsilon-greedy: demonstrations in the replay",
            0.0, 1.0);
  }
};

// eq. 6.8, applied once per finished episode.
class EpisodeDecayEpsilon {
 public:
  EpisodeDecayEpsilon(double start, double beta, double min) : eps_(start), beta_(beta), min_(min) {}
  double value() const { return eps_; }
  void OnEpisodeEnd() { eps_ = std::max(min_, eps_ * (1.0 - beta_)); }

 private:
  double eps_, beta_, min_;
};

// Ape-X's epsilon of actor i among n actors.
double ApexEpsilon(int i, int n, double base = 0.4, double alpha = 7.0);

// Epsilon-greedy acting with its own copy of the network (as a worker holds one): the learner
// broadcasts its parameters; the agent never touches the learner's network.
class EpsilonGreedyAgent {
 public:
  EpsilonGreedyAgent(const nn::NetworkSpec& spec, uint64_t seed);
  void SetParameters(std::span<const float> flat, uint64_t version);
  uint64_t version() const { return version_; }
  // a_j = uniform random action with probability epsilon[j], else argmax_a Q(s_j, a).
  // obs: [obs_dim, B], epsilon: [B], actions: [B]
  void Act(const nn::ConstMatRef& obs, std::span<const float> epsilon, std::span<int32_t> actions);
  nn::QNetwork& network() { return net_; }

 private:
  nn::QNetwork net_;
  std::mt19937_64 rng_;
  uint64_t version_ = 0;
};

}  // namespace wingman::learner
