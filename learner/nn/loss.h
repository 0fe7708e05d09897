// Regression losses for the TD error, weighted (importance weights of prioritised replay; all ones
// otherwise) and averaged over the batch. Each returns the loss and writes dL/dpred.
#pragma once

#include "learner/nn/layers.h"

namespace wingman::learner::nn {

enum class Loss { kMse, kHuber };
const char* ToString(Loss loss);          // "mse" | "huber"
Loss ParseLoss(const std::string& name);  // throws std::invalid_argument

// L = (1/B) sum_j w_j (pred_j - target_j)^2;   dL/dpred_j = 2 w_j (pred_j - target_j) / B.
// pred, target, weights, grad: [B].
float MseLoss(const ConstVecRef& pred, const ConstVecRef& target, const ConstVecRef& weights,
              VecRef grad);

// L = (1/B) sum_j w_j h(pred_j - target_j) with h(d) = d^2/2 if |d| <= k, else k (|d| - k/2);
// dL/dpred_j = w_j clamp(pred_j - target_j, -k, k) / B.   (PyTorch's smooth_l1 for k = 1.)
float HuberLoss(const ConstVecRef& pred, const ConstVecRef& target, const ConstVecRef& weights,
                float k, VecRef grad);

}  // namespace wingman::learner::nn
