// The learner metrics of the on-policy family (A3C, A2C, PPO) averaged over the updates of one
// metrics row: `wingman train` (learner/on_policy_trainer.h) and the DDS learner
// (transport/on_policy_learner.cpp) both write their metrics.jsonl rows from this window.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "learner/a3c.h"
#include "learner/policy_loss.h"
#include "learner/ppo.h"

namespace wingman::learner {

class OnPolicyMetricsWindow {
 public:
  // One applied update: its loss terms, explained variance, gradient norm and lag. An A3C/A2C
  // update also adds its mean pi/mu; PPO's lag counts as 0.
  void Add(const A3cMetrics& m);
  void Add(const PpoMetrics& m);

  int updates() const { return n_; }
  // Mean pi/mu of the window's A3C/A2C updates (0 for an empty window).
  double mean_rho() const { return n_ ? rho_ / n_ : 0.0; }

  // The means, by metric name in this order: policy_loss, value_loss, entropy, approx_kl,
  // clip_fraction (only with `clip_fraction`), explained_variance, grad_norm, lag. All 0 for an
  // empty window.
  std::vector<std::pair<std::string, double>> Means(bool clip_fraction) const;

  // Starts the next row's window.
  void Clear() { *this = OnPolicyMetricsWindow{}; }

 private:
  void AddTerms(const PolicyLossTerms& t, float explained, float grad_norm, double lag);

  int n_ = 0;
  double pg_ = 0, vl_ = 0, ent_ = 0, kl_ = 0, clip_ = 0, ev_ = 0, grad_ = 0, lag_ = 0, rho_ = 0;
};

}  // namespace wingman::learner
