// The actor-critic losses shared by A3C and PPO, on a batch of N samples, in the papers' names:
//
//   policy (A3C, thesis eq. 4.4, as a loss to minimise):
//     pg_loss = -(1/N) sum_t log pi(a_t|s_t) A_t
//   policy (PPO, thesis eq. 4.8, Schulman et al. 2017 eq. 7):
//     ratio_t = exp(log pi(a_t|s_t) - log pi_old(a_t|s_t))
//     pg_loss = -(1/N) sum_t min(ratio_t A_t, clip(ratio_t, 1 - eps, 1 + eps) A_t)
//   value:    v_loss  = (1/N) sum_t 1/2 (V(s_t) - R_t)^2
//   entropy:  H       = (1/N) sum_t -sum_a pi(a|s_t) log pi(a|s_t)
//   total:    L = pg_loss + value_coef * v_loss - entropy_coef * H
//
// Gradients with respect to the logits and the values are written for ActorCritic::Backward.
// The advantages and targets are constants (no gradient flows into them).
#pragma once

#include <cstdint>
#include <span>

#include "learner/nn/layers.h"

namespace wingman::learner {

enum class PolicyObjective { kVanilla, kClipped };

struct PolicyLossOptions {
  PolicyObjective objective = PolicyObjective::kVanilla;
  float clip_eps = 0.2f;       // epsilon of eq. 4.8 (clipped objective)
  float value_coef = 0.5f;     // c_1 of Schulman et al. 2017 eq. 9
  float entropy_coef = 0.01f;  // beta of eq. 4.4 (c_2 of eq. 9)
};

struct PolicyLossBatch {
  std::span<const int32_t> actions;     // [N]
  std::span<const float> old_log_prob;  // [N] log pi_old(a_t|s_t) (clipped objective only)
  std::span<const float> advantages;    // [N] A_t
  std::span<const float> returns;       // [N] value targets R_t
};

struct PolicyLossTerms {
  float total = 0;
  float policy_loss = 0;
  float value_loss = 0;
  float entropy = 0;
  float approx_kl = 0;      // (1/N) sum (ratio - 1) - log ratio  (Schulman's k3 estimator)
  float clip_fraction = 0;  // share of samples with |ratio - 1| > eps
};

class PolicyLoss {
 public:
  explicit PolicyLoss(const PolicyLossOptions& options) : options_(options) {}
  // logits: [A, N], values: [N]. Writes dlogits [A, N] and dvalues [N] (dL/d of each).
  // Throws std::invalid_argument on mismatched sizes or an action outside [0, A).
  PolicyLossTerms Compute(const nn::ConstMatRef& logits, const nn::ConstVecRef& values,
                          const PolicyLossBatch& batch, nn::MatRef dlogits, nn::VecRef dvalues);
  const PolicyLossOptions& options() const { return options_; }

 private:
  PolicyLossOptions options_;
  nn::MatrixXf log_prob_;   // [A, N]
  nn::MatrixXf dlog_prob_;  // [A, N]
};

}  // namespace wingman::learner
