#include "learner/on_policy_metrics.h"

namespace wingman::learner {

void OnPolicyMetricsWindow::AddTerms(const PolicyLossTerms& t, float explained, float grad_norm,
                                     double lag) {
  ++n_;
  pg_ += t.policy_loss;
  vl_ += t.value_loss;
  ent_ += t.entropy;
  kl_ += t.approx_kl;
  clip_ += t.clip_fraction;
  ev_ += explained;
  grad_ += grad_norm;
  lag_ += lag;
}

void OnPolicyMetricsWindow::Add(const A3cMetrics& m) {
  AddTerms(m.loss, m.explained_variance, m.grad_norm, static_cast<double>(m.lag));
  rho_ += m.mean_rho;
}

void OnPolicyMetricsWindow::Add(const PpoMetrics& m) {
  AddTerms(m.loss, m.explained_variance, m.grad_norm, 0.0);
}

std::vector<std::pair<std::string, double>> OnPolicyMetricsWindow::Means(bool clip_fraction) const {
  const double inv = n_ ? 1.0 / n_ : 0.0;
  std::vector<std::pair<std::string, double>> out = {{"policy_loss", pg_ * inv},
                                                     {"value_loss", vl_ * inv},
                                                     {"entropy", ent_ * inv},
                                                     {"approx_kl", kl_ * inv}};
  if (clip_fraction) out.emplace_back("clip_fraction", clip_ * inv);
  out.insert(out.end(), {{"explained_variance", ev_ * inv},
                         {"grad_norm", grad_ * inv},
                         {"lag", lag_ * inv}});
  return out;
}

}  // namespace wingman::learner
