// Optimisers over a network's flat parameter vector (one contiguous std::vector<float>, see
// network.h), so a step is one vectorised pass and costs nothing to look up.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace wingman::learner::nn {

// Scales `grads` in place so that its L2 norm is at most `max_norm` (max_norm <= 0: no clipping).
// Returns the norm before clipping (the metric "grad_norm").
float ClipGradNorm(std::span<float> grads, float max_norm);

struct OptimizerOptions {
  std::string kind = "adam";  // adam | rmsprop
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;        // Adam: decay of the first moment
  float beta2 = 0.999f;      // Adam: decay of the second moment
  float rms_alpha = 0.99f;   // RMSProp: decay of the mean square
  float eps = 1e-8f;         // added to the root of the second moment
};

// Adam (Kingma & Ba 2015), as PyTorch writes it:
//   m <- b1 m + (1-b1) g;  v <- b2 v + (1-b2) g^2;
//   p <- p - lr * (m / (1-b1^t)) / (sqrt(v / (1-b2^t)) + eps)
// RMSProp (Tieleman & Hinton 2012, PyTorch form): v <- a v + (1-a) g^2;  p <- p - lr g / (sqrt(v)+eps)
class Optimizer {
 public:
  Optimizer(int64_t parameter_count, const OptimizerOptions& options);  // throws on bad options
  void Step(std::span<float> params, std::span<const float> grads);
  int64_t steps() const { return t_; }
  // Changes the step size from the next Step on (learning-rate schedules); throws unless > 0.
  void set_learning_rate(float learning_rate);
  const OptimizerOptions& options() const { return options_; }
  // The state a training checkpoint keeps (learner/learner_state.h): t and the moments.   [P]
  std::span<const float> first_moment() const { return {m_.data(), m_.size()}; }
  std::span<const float> second_moment() const { return {v_.data(), v_.size()}; }
  // Restores a saved state; throws std::invalid_argument if a size does not fit this optimiser.
  void SetState(int64_t steps, std::span<const float> m, std::span<const float> v);

 private:
  OptimizerOptions options_;
  bool adam_;
  int64_t t_ = 0;
  std::vector<float, Eigen::aligned_allocator<float>> m_;  // Adam first moment [P]
  std::vector<float, Eigen::aligned_allocator<float>> v_;  // second moment / mean square [P]
};

}  // namespace wingman::learner::nn
