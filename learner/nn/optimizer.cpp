#include "learner/nn/optimizer.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wingman::learner::nn {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

float ClipGradNorm(std::span<float> grads, float max_norm) {
  ArrayMap g(grads.data(), static_cast<Eigen::Index>(grads.size()));
  const float norm = std::sqrt(g.square().sum());
  if (max_norm > 0.0f && norm > max_norm && std::isfinite(norm)) g *= max_norm / norm;
  return norm;
}

Optimizer::Optimizer(int64_t parameter_count, const OptimizerOptions& options)
    : options_(options), adam_(options.kind == "adam") {
  if (options.kind != "adam" && options.kind != "rmsprop") {
    throw std::invalid_argument("unknown optimizer '" + options.kind + "' (allowed: adam, rmsprop)");
  }
  if (!(options.learning_rate > 0.0f) || !std::isfinite(options.learning_rate)) {
    throw std::invalid_argument("optimizer learning_rate must be > 0, got " +
                                std::to_string(options.learning_rate));
  }
  m_.assign(adam_ ? parameter_count : 0, 0.0f);
  v_.assign(parameter_count, 0.0f);
}

void Optimizer::SetState(int64_t steps, std::span<const float> m, std::span<const float> v) {
  if (steps < 0 || m.size() != m_.size() || v.size() != v_.size()) {
    throw std::invalid_argument("optimizer state: step " + std::to_string(steps) + ", " +
                                std::to_string(m.size()) + " and " + std::to_string(v.size()) +
                                " moments, this optimiser has " + std::to_string(m_.size()) +
                                " and " + std::to_string(v_.size()));
  }
  t_ = steps;
  std::copy(m.begin(), m.end(), m_.begin());
  std::copy(v.begin(), v.end(), v_.begin());
}

void Optimizer::Step(std::span<float> params, std::span<const float> grads) {
  const auto n = static_cast<Eigen::Index>(v_.size());
  if (static_cast<Eigen::Index>(params.size()) != n || static_cast<Eigen::Index>(grads.size()) != n) {
    throw std::invalid_argument("optimizer step: expected " + std::to_string(n) +
                                " parameters, got " + std::to_string(params.size()) + " and " +
                                std::to_string(grads.size()) + " gradients");
  }
  ++t_;
  ArrayMap p(params.data(), n);
  ConstArrayMap g(grads.data(), n);
  ArrayMap v(v_.data(), n);
  const auto& o = options_;
  if (adam_) {
    ArrayMap m(m_.data(), n);
    const float bias1 = 1.0f - std::pow(o.beta1, static_cast<float>(t_));
    const float bias2 = 1.0f - std::pow(o.beta2, static_cast<float>(t_));
    const float step = o.learning_rate / bias1;
    const float inv_sqrt_bias2 = 1.0f / std::sqrt(bias2);
    m = o.beta1 * m + (1.0f - o.beta1) * g;
    v = o.beta2 * v + (1.0f - o.beta2) * g.square();
    p -= step * m / (v.sqrt() * inv_sqrt_bias2 + o.eps);
  } else {
    v = o.rms_alpha * v + (1.0f - o.rms_alpha) * g.square();
    p -= o.learning_rate * g / (v.sqrt() + o.eps);
  }
}

void Optimizer::set_learning_rate(float learning_rate) {
  if (!(learning_rate > 0.0f) || !std::isfinite(learning_rate)) {
    throw std::invalid_argument("optimizer learning_rate must be > 0, got " +
                                std::to_string(learning_rate));
  }
  options_.learning_rate = learning_rate;
}

}  // namespace wingman::learner::nn
