#include "learner/nn/loss.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wingman::learner::nn {

const char* ToString(Loss loss) { return loss == Loss::kMse ? "mse" : "huber"; }

Loss ParseLoss(const std::string& name) {
  if (name == "mse") return Loss::kMse;
  if (name == "huber") return Loss::kHuber;
  throw std::invalid_argument("unknown loss '" + name + "' (allowed: mse, huber)");
}

float MseLoss(const ConstVecRef& pred, const ConstVecRef& target, const ConstVecRef& weights,
              VecRef grad) {
  const float inv_b = 1.0f / static_cast<float>(pred.size());
  float loss = 0.0f;
  for (Eigen::Index j = 0; j < pred.size(); ++j) {
    const float d = pred[j] - target[j];
    loss += weights[j] * d * d;
    grad[j] = 2.0f * weights[j] * d * inv_b;
  }
  return loss * inv_b;
}

float HuberLoss(const ConstVecRef& pred, const ConstVecRef& target, const ConstVecRef& weights,
                float k, VecRef grad) {
  const float inv_b = 1.0f / static_cast<float>(pred.size());
  float loss = 0.0f;
  for (Eigen::Index j = 0; j < pred.size(); ++j) {
    const float d = pred[j] - target[j];
    const float ad = std::abs(d);
    loss += weights[j] * (ad <= k ? 0.5f * d * d : k * (ad - 0.5f * k));
    grad[j] = weights[j] * std::clamp(d, -k, k) * inv_b;
  }
  return loss * inv_b;
}

}  // namespace wingman::learner::nn
