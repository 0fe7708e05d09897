// PPO with the clipped objective (Schulman et al. 2017; thesis eq. 4.8, algorithm 4.2).
//
// Per update, on a batch of segments all acted with the current policy pi_old:
//   GAE(lambda) advantages A_t and returns R_t = A_t + V_old(s_t)            (advantage.h)
//   for `epochs` epochs, for each of `minibatches` shuffled mini-batches:
//     ratio_t = pi(a_t|s_t) / pi_old(a_t|s_t)
//     L = -(1/M) sum min(ratio_t A_t, clip(ratio_t, 1-eps, 1+eps) A_t)
//         + c_v (1/M) sum 1/2 (V(s_t) - R_t)^2 - beta H(pi(.|s_t))            (policy_loss.h)
//     (A_t normalised to zero mean and unit variance per mini-batch when normalize_advantages)
//     one Adam step; stop the epochs early when approx KL > target_kl (if target_kl > 0).
// Feed-forward mini-batches are random samples; recurrent ones are random whole sequences (the T
// steps of one environment from its segment's initial state), so BPTT sees each sequence intact.
//
// On-policy: a segment acted with another policy version than the learner's is stale; it is
// counted and dropped, never used.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "common/messages.h"
#include "learner/nn/actor_critic.h"
#include "learner/nn/optimizer.h"
#include "learner/policy_loss.h"
#include "learner/rollout.h"

namespace wingman::learner {

struct PpoOptions {
  double gamma = 0.99;               // discount factor
  double gae_lambda = 0.95;          // lambda of GAE
  double reward_scale = 0.01;        // rewards are multiplied by this before GAE
  int rollout_steps = 128;           // steps per segment
  int segments_per_update = 1;       // segments in one update batch
  int epochs = 4;                    // passes over the batch
  int minibatches = 4;               // mini-batches per epoch
  double learning_rate = 5e-4;       // Adam step size (annealed to 0 with anneal_lr)
  double adam_eps = 1e-5;            // Adam epsilon
  bool anneal_lr = true;             // learning rate decays linearly to 0 over the budget
  double clip_eps = 0.2;             // epsilon of eq. 4.8
  double value_coef = 0.5;           // c_1: value loss weight
  double entropy_coef = 0.01;        // c_2 (beta): entropy bonus
  double max_grad_norm = 0.5;        // gradient L2-norm clip (0: off)
  bool normalize_advantages = true;  // per mini-batch
  double target_kl = 0.0;            // early stop of the epochs when approx KL exceeds it (0: off)
  int metrics_every = 1;             // updates per metrics line
  nn::ActorCriticOptions network;
  template <class V>
  void Visit(V& v) {
    v.Field("gamma", gamma, "discount factor", 0.0, 1.0);
    v.Field("gae_lambda", gae_lambda, "GAE lambda", 0.0, 1.0);
    v.Field("reward_scale", reward_scale,
            "rewards are multiplied by this before GAE (keeps the value loss of a shared trunk "
            "from drowning the policy gradient when r_goal = 150)",
            1e-6, 1e6);
    v.Field("rollout_steps", rollout_steps, "steps per segment", 1, 100000);
    v.Field("segments_per_update", segments_per_update, "segments per update batch", 1, 100000);
    v.Field("epochs", epochs, "epochs over each batch", 1, 1000);
    v.Field("minibatches", minibatches, "mini-batches per epoch", 1, 100000);
    v.Field("learning_rate", learning_rate, "Adam step size", 1e-8, 1.0);
    v.Field("adam_eps", adam_eps, "Adam epsilon", 1e-12, 1.0);
    v.Field("anneal_lr", anneal_lr,
            "decay the learning rate linearly to 0 over the training budget (CleanRL's anneal_lr)");
    v.Field("clip_eps", clip_eps, "clip range epsilon (eq. 4.8)", 0.0, 10.0);
    v.Field("value_coef", value_coef, "value loss weight c_1", 0.0, 100.0);
    v.Field("entropy_coef", entropy_coef, "entropy bonus c_2", 0.0, 10.0);
    v.Field("max_grad_norm", max_grad_norm, "gradient L2-norm clip (0: off)", 0.0, 1e9);
    v.Field("normalize_advantages", normalize_advantages, "normalise advantages per mini-batch");
    v.Field("target_kl", target_kl, "early stop when approx KL exceeds this (0: off)", 0.0, 100.0);
    v.Field("metrics_every", metrics_every, "updates per learner metrics line", 1, 1000000);
    v.Section("network", network);
  }
};

struct PpoMetrics {
  bool updated = false;
  int epochs_done = 0;
  int minibatch_steps = 0;
  bool early_stopped = false;
  uint64_t samples = 0;
  PolicyLossTerms loss;  // means over the mini-batch steps (approx_kl: of the last epoch)
  float explained_variance = 0;
  float grad_norm = 0;  // mean before clipping
};

class PpoLearner {
 public:
  PpoLearner(const PpoOptions& options, const nn::ActorCriticSpec& spec, uint64_t seed);
  // Queues a segment acted with version(); a stale one (other version) or a malformed one is
  // counted and dropped. Returns whether it was queued.
  bool Add(const RolloutSegment& segment);
  bool Ready() const { return static_cast<int>(queue_.size()) >= options_.segments_per_update; }
  // Runs the update on the queued segments (version() + 1 afterwards) and clears the queue.
  PpoMetrics Update();
  // The share of the training budget done, in [0, 1]: with anneal_lr the next updates use
  // learning_rate * (1 - done) (kept above 1e-3 of it so the step size stays > 0).
  void SetProgress(double done);

  uint64_t version() const { return version_; }
  uint64_t stale() const { return stale_; }
  uint64_t rejected() const { return rejected_; }
  uint64_t max_stale_lag() const { return max_stale_lag_; }
  nn::ActorCritic& network() { return net_; }
  const nn::ActorCritic& network() const { return net_; }
  const PpoOptions& options() const { return options_; }
  // For training-state checkpoints (learner/learner_state.h); the queue is not part of the state
  // (a resumed learner gathers a new batch).
  const nn::Optimizer& optimizer() const { return optimizer_; }
  nn::Optimizer& mutable_optimizer() { return optimizer_; }
  const std::mt19937_64& rng() const { return rng_; }
  std::mt19937_64& mutable_rng() { return rng_; }
  void SetCounters(uint64_t version, uint64_t stale, uint64_t rejected, uint64_t max_stale_lag) {
    version_ = version, stale_ = stale, rejected_ = rejected, max_stale_lag_ = max_stale_lag;
    queue_.clear();
  }

 private:
  void BuildBatch();
  float MinibatchStep(std::span<const int> sequences_or_samples, PolicyLossTerms* terms);

  PpoOptions options_;
  nn::ActorCritic net_;
  nn::Optimizer optimizer_;
  PolicyLoss loss_;
  std::mt19937_64 rng_;
  std::vector<RolloutSegment> queue_;
  uint64_t version_ = 0, stale_ = 0, rejected_ = 0, max_stale_lag_ = 0;

  // The batch in sequence-major order: sample g = q * T + t is step t of sequence q.
  int steps_ = 0, sequences_ = 0;
  nn::MatrixXf obs_;                                                 // [obs_dim, Q*T]
  nn::MatrixXf state0_;                                              // [S, Q]
  std::vector<uint8_t> reset_;                                       // [Q*T]
  std::vector<int32_t> actions_;                                     // [Q*T]
  std::vector<float> old_logp_, advantages_, returns_, old_values_;  // [Q*T]
  // Mini-batch buffers (time-major for sequences: column t * B + j).
  nn::MatrixXf mb_obs_, mb_state0_, dlogits_;
  nn::VectorXf dvalues_;
  std::vector<uint8_t> mb_reset_;
  std::vector<int32_t> mb_actions_;
  std::vector<float> mb_logp_, mb_ret_;
  nn::AlignedFloats mb_adv_;  // aligned: its mean and deviation are Eigen reductions
};

}  // namespace wingman::learner
