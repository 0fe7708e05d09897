// Double DQN (thesis eq. 4.2; van Hasselt et al. 2016): the online network picks the next
// action, the target network evaluates it:
//
//   a*_j = argmax_a Q(s'_j, a; theta)
//   y_j  = r_j + gamma^n (1 - d_j) Q'(s'_j, a*_j; theta')
//   theta <- theta - lr grad_theta mean_j l(y_j - Q(s_j, a_j; theta))
//
// With network.head = dueling this is Dueling Double DQN (eq. 4.3, Wang et al. 2016).
// The online network evaluates [s_j | s'_j] in one pass of 2B columns.
#pragma once

#include "learner/q_learning.h"

namespace wingman::learner {

class DoubleDqn final : public QLearner {
 public:
  using QLearner::QLearner;
  UpdateMetrics Update(const Batch& batch) override;
  const char* name() const override {
    return online_.spec().head == nn::Head::kDueling ? "dueling" : "ddqn";
  }
};

}  // namespace wingman::learner
