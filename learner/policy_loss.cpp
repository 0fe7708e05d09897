#include "learner/policy_loss.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wingman::learner {

PolicyLossTerms PolicyLoss::Compute(const nn::ConstMatRef& logits, const nn::ConstVecRef& values,
                                    const PolicyLossBatch& batch, nn::MatRef dlogits,
                                    nn::VecRef dvalues) {
  const Eigen::Index A = logits.rows(), N = logits.cols();
  const bool clipped = options_.objective == PolicyObjective::kClipped;
  const auto n = static_cast<size_t>(N);
  if (values.size() != N || batch.actions.size() != n || batch.advantages.size() != n ||
      batch.returns.size() != n || (clipped && batch.old_log_prob.size() != n) ||
      dlogits.rows() != A || dlogits.cols() != N || dvalues.size() != N || N == 0) {
    throw std::invalid_argument("policy loss: sizes do not match the " + std::to_string(N) +
                                " samples of the logits");
  }
  if (log_prob_.rows() != A || log_prob_.cols() != N) {
    log_prob_.resize(A, N);
    dlog_prob_.resize(A, N);
  }
  nn::LogSoftmaxForward(logits, log_prob_);  // log pi(.|s_t)   [A, N]
  const float inv_n = 1.0f / static_cast<float>(N);
  const float lo = 1.0f - options_.clip_eps, hi = 1.0f + options_.clip_eps;
  double pg = 0, vl = 0, ent = 0, kl = 0;
  int64_t clipped_count = 0;
  for (Eigen::Index j = 0; j < N; ++j) {
    const int32_t a = batch.actions[j];
    if (a < 0 || a >= A) {
      throw std::invalid_argument("policy loss: action " + std::to_string(a) + " of sample " +
                                  std::to_string(j) + " is outside [0, " + std::to_string(A) + ")");
    }
    const auto logp = log_prob_.col(j).array();  // [A]
    const auto p = logp.exp();
    const float h = -(p * logp).sum();
    const float adv = batch.advantages[j];
    // dH/dlog pi_i = -pi_i (log pi_i + 1), so -beta H contributes +beta pi_i (log pi_i + 1) / N.
    dlog_prob_.col(j) = (options_.entropy_coef * inv_n * p * (logp + 1.0f)).matrix();
    float dlogp_a;  // dL_pi / dlog pi(a_t|s_t)
    if (clipped) {
      const float log_ratio = logp[a] - batch.old_log_prob[j];
      const float ratio = std::exp(log_ratio);
      const float unclipped = ratio * adv, clipped_term = std::clamp(ratio, lo, hi) * adv;
      // The min picks the unclipped term (gradient ratio A) unless the clipped one is smaller,
      // which happens only with the ratio outside [1 - eps, 1 + eps] on the side A pushes it to.
      const bool use_unclipped = unclipped <= clipped_term;
      pg -= use_unclipped ? unclipped : clipped_term;
      dlogp_a = use_unclipped ? -unclipped * inv_n : 0.0f;
      kl += (ratio - 1.0f) - log_ratio;
      clipped_count += std::abs(ratio - 1.0f) > options_.clip_eps;
    } else {
      pg -= logp[a] * adv;
      dlogp_a = -adv * inv_n;
    }
    dlog_prob_(a, j) += dlogp_a;
    const float dv = values[j] - batch.returns[j];
    vl += 0.5 * dv * dv;
    dvalues[j] = options_.value_coef * dv * inv_n;
    ent += h;
  }
  nn::LogSoftmaxBackward(log_prob_, dlog_prob_, dlogits);
  PolicyLossTerms t;
  t.policy_loss = static_cast<float>(pg * inv_n);
  t.value_loss = static_cast<float>(vl * inv_n);
  t.entropy = static_cast<float>(ent * inv_n);
  t.approx_kl = static_cast<float>(kl * inv_n);
  t.clip_fraction = static_cast<float>(clipped_count) * inv_n;
  t.total = t.policy_loss + options_.value_coef * t.value_loss - options_.entropy_coef * t.entropy;
  return t;
}

}  // namespace wingman::learner
