#include <algorithm>
#include "learner/a3c.h"

#include <cmath>
#include <stdexcept>

namespace wingman::learner {
namespace {

nn::OptimizerOptions MakeOptimizer(const A3cOptions& o) {
  nn::OptimizerOptions opt;
  opt.kind = o.optimizer;
  opt.learning_rate = static_cast<float>(o.learning_rate);
  opt.rms_alpha = static_cast<float>(o.rms_alpha);
  opt.eps = static_cast<float>(o.rms_eps);
  return opt;
}

PolicyLossOptions MakeLoss(const A3cOptions& o) {
  PolicyLossOptions l;
  l.objective = PolicyObjective::kVanilla;
  l.value_coef = static_cast<float>(o.value_coef);
  l.entropy_coef = static_cast<float>(o.entropy_coef);
  return l;
}

}  // namespace

A3cLearner::A3cLearner(const A3cOptions& options, const nn::ActorCriticSpec& spec, uint64_t seed)
    : options_(options),
      net_(spec),
      optimizer_(spec.ParameterCount(), MakeOptimizer(options)),
      loss_(MakeLoss(options)) {
  if (options.correction != "none" && options.correction != "vtrace") {
    throw std::invalid_argument("a3c.correction: unknown value '" + options.correction +
                                "' (allowed: none, vtrace)");
  }
  net_.Initialize(nn::ParseInit(options.network.init), seed);
}

A3cMetrics A3cLearner::Update(const RolloutSegment& seg) {
  A3cMetrics m;
  m.rejected_reason = CheckSegment(seg, net_.spec());
  if (!m.rejected_reason.empty()) {
    ++rejected_;
    return m;
  }
  m.lag = version_ >= seg.policy_version ? version_ - seg.policy_version : 0;
  MakeSegmentInputs(seg, net_.state_dim(), &inputs_);
  const int T = inputs_.steps, E = inputs_.envs;
  const size_t n = static_cast<size_t>(T) * E;
  net_.Forward(inputs_.obs, T + 1, inputs_.reset.data(), inputs_.state0);
  const auto& values = net_.values();  // V(s_0..s_T) with the current weights   [(T+1)*E]
  rewards_.assign(seg.rewards.begin(), seg.rewards.end());
  for (float& r : rewards_) r *= static_cast<float>(options_.reward_scale);
  SegmentView view{T,
                   E,
                   rewards_,
                   {values.data(), n},
                   {values.data() + n, static_cast<size_t>(E)},
                   seg.terminal,
                   seg.truncated,
                   {}};
  returns_.resize(n);
  advantages_.resize(n);
  log_rho_.resize(n);
  LogProbOfActions(net_.logits(), seg.actions, log_rho_);
  double rho_sum = 0, kl_sum = 0;
  for (size_t i = 0; i < n; ++i) {
    log_rho_[i] -= seg.behaviour_logp[i];  // log pi(a|s) - log mu(a|s)
    const double rho = std::exp(log_rho_[i]);
    rho_sum += rho;
    kl_sum += (rho - 1.0) - log_rho_[i];  // k3 estimate of KL(mu || pi)
  }
  m.mean_rho = static_cast<float>(rho_sum / n);
  if (options_.correction == "vtrace") {
    VTraceOptions vt;
    vt.rho_bar = static_cast<float>(options_.rho_bar);
    vt.c_bar = static_cast<float>(options_.c_bar);
    VTrace(view, log_rho_, static_cast<float>(options_.gamma), vt, returns_, advantages_);
  } else {
    NStepReturns(view, static_cast<float>(options_.gamma), returns_, advantages_);
  }
  m.explained_variance = ExplainedVariance(view.values, returns_);
  const Eigen::Index A = net_.spec().num_actions, cols = static_cast<Eigen::Index>(n);
  dlogits_.setZero(A, cols + E);  // the bootstrap step gets no gradient
  dvalues_.setZero(cols + E);
  PolicyLossBatch batch{seg.actions, {}, advantages_, returns_};
  m.loss = loss_.Compute(net_.logits().leftCols(cols), values.head(cols), batch,
                         dlogits_.leftCols(cols), dvalues_.head(cols));
  m.loss.approx_kl = static_cast<float>(kl_sum / n);
  if (!std::isfinite(m.loss.total)) {
    ++rejected_;
    m.rejected_reason = "non-finite loss";
    return m;
  }
  net_.Backward(dlogits_, dvalues_);
  m.grad_norm = nn::ClipGradNorm(net_.gradients(), static_cast<float>(options_.max_grad_norm));
  if (!std::isfinite(m.grad_norm)) {
    ++rejected_;
    m.rejected_reason = "non-finite gradient";
    return m;
  }
  optimizer_.Step(net_.parameters(), net_.gradients());
  ++version_;
  m.accepted = true;
  return m;
}

void A3cLearner::SetProgress(double done) {
  if (!options_.anneal_lr) return;
  const double left = std::clamp(1.0 - done, 1e-3, 1.0);
  optimizer_.set_learning_rate(static_cast<float>(options_.learning_rate * left));
}

}  // namespace wingman::learner
