#include "learner/q_learning.h"

#include <cmath>
#include <stdexcept>

#include "learner/double_dqn.h"
#include "learner/dqn.h"
#include "learner/nn/loss.h"

namespace wingman::learner {
namespace {

nn::OptimizerOptions MakeOptimizerOptions(const DqnOptions& o) {
  nn::OptimizerOptions opt;
  opt.kind = o.optimizer;
  opt.learning_rate = static_cast<float>(o.learning_rate);
  return opt;
}

}  // namespace

QLearner::QLearner(const DqnOptions& options, const nn::NetworkSpec& spec, nn::Init init,
                   uint64_t seed)
    : options_(options),
      online_(spec),
      target_(spec),
      optimizer_(spec.ParameterCount(), MakeOptimizerOptions(options)),
      loss_(nn::ParseLoss(options.loss)) {
  if (options.batch_size < 1) {
    throw std::invalid_argument("dqn.batch_size must be >= 1, got " + std::to_string(options.batch_size));
  }
  if (options.target_update != "soft" && options.target_update != "hard") {
    throw std::invalid_argument("dqn.target_update must be soft or hard, got '" +
                                options.target_update + "'");
  }
  if (!(options.reward_scale > 0.0)) {
    throw std::invalid_argument("dqn.reward_scale must be > 0, got " +
                                std::to_string(options.reward_scale));
  }
  reward_scale_ = static_cast<float>(options.reward_scale);
  online_.Initialize(init, seed);
  target_.SetParameters(online_.parameters());  // theta' <- theta
  for (int n = 0; n <= 255; ++n) gamma_pow_.push_back(static_cast<float>(std::pow(options.gamma, n)));
}

bool QLearner::BatchIsFinite(const Batch& batch) const {
  const int a_max = online_.spec().num_actions;
  for (int j = 0; j < batch.size; ++j) {
    if (batch.actions[j] < 0 || batch.actions[j] >= a_max) {
      throw std::invalid_argument("batch action " + std::to_string(batch.actions[j]) +
                                  " out of range [0, " + std::to_string(a_max) + ")");
    }
  }
  return batch.states.allFinite() && batch.rewards.allFinite() && batch.weights.allFinite();
}

UpdateMetrics QLearner::Reject() {
  ++rejected_;
  return UpdateMetrics{};
}

UpdateMetrics QLearner::TdStep(const Batch& batch, const Eigen::Ref<const Eigen::MatrixXf>& q,
                               const Eigen::VectorXf& td_target) {
  const int B = batch.size;
  const int A = online_.spec().num_actions;
  if (!td_target.allFinite()) return Reject();
  q_taken_.resize(B);
  dloss_.resize(B);
  td_abs_.resize(B);
  for (int j = 0; j < B; ++j) q_taken_[j] = q(batch.actions[j], j);  // Q(s_j, a_j)   [B]

  // L = mean_j w_j l(Q(s_j, a_j) - y_j)   (eq. 4.1 with l = square, or Huber)
  const float loss = loss_ == nn::Loss::kMse
                         ? nn::MseLoss(q_taken_, td_target, batch.weights, dloss_)
                         : nn::HuberLoss(q_taken_, td_target, batch.weights,
                                         static_cast<float>(options_.huber_delta), dloss_);
  if (!std::isfinite(loss)) return Reject();

  // dL/dQ(s_j, .) is non-zero only at the taken action.   [A, B]
  if (dq_.rows() != A || dq_.cols() != B) dq_.resize(A, B);
  dq_.setZero();
  for (int j = 0; j < B; ++j) dq_(batch.actions[j], j) = dloss_[j];
  online_.Backward(dq_);
  const float grad_norm =
      nn::ClipGradNorm(online_.gradients(), static_cast<float>(options_.max_grad_norm));
  if (!std::isfinite(grad_norm)) return Reject();
  optimizer_.Step(online_.parameters(), online_.gradients());
  ++updates_;

  // Target network: soft theta' <- tau theta + (1 - tau) theta', or a hard copy, every K updates.
  if (updates_ % static_cast<uint64_t>(options_.target_update_every) == 0) {
    const float tau = options_.target_update == "soft" ? static_cast<float>(options_.tau) : 1.0f;
    target_.SoftUpdateFrom(online_, tau);
  }

  UpdateMetrics m;
  m.accepted = true;
  m.loss = loss;
  m.q_taken = q_taken_.mean();
  m.target = td_target.mean();
  float td_sum = 0;
  for (int j = 0; j < B; ++j) {
    td_abs_[j] = std::abs(q_taken_[j] - td_target[j]);
    td_sum += td_abs_[j];
  }
  m.td_abs = td_sum / static_cast<float>(B);
  m.grad_norm = grad_norm;
  return m;
}

std::unique_ptr<QLearner> MakeQLearner(const std::string& algo, const DqnOptions& options,
                                       nn::NetworkSpec spec, nn::Init init, uint64_t seed) {
  if (algo == "dqn") return std::make_unique<Dqn>(options, spec, init, seed);
  if (algo == "ddqn") return std::make_unique<DoubleDqn>(options, spec, init, seed);
  if (algo == "dueling") {
    spec.head = nn::Head::kDueling;
    return std::make_unique<DoubleDqn>(options, spec, init, seed);
  }
  throw std::invalid_argument("unknown algorithm '" + algo + "' (allowed: dqn, ddqn, dueling)");
}

void MetricsWindow::Add(const UpdateMetrics& m) {
  if (!m.accepted) {
    ++rejected_;
    return;
  }
  ++count_;
  loss_ += m.loss;
  q_ += m.q_taken;
  target_ += m.target;
  td_ += m.td_abs;
  grad_ += m.grad_norm;
}

UpdateMetrics MetricsWindow::Mean() const {
  UpdateMetrics m;
  if (count_ == 0) return m;
  const double n = static_cast<double>(count_);
  m.accepted = true;
  m.loss = static_cast<float>(loss_ / n);
  m.q_taken = static_cast<float>(q_ / n);
  m.target = static_cast<float>(target_ / n);
  m.td_abs = static_cast<float>(td_ / n);
  m.grad_norm = static_cast<float>(grad_ / n);
  return m;
}

}  // namespace wingman::learner
