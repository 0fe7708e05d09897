// DQN with experience replay (thesis algorithm 4.1; Mnih et al. 2015) with a target network:
//
//   y_j = r_j                                      if the episode terminates at s'_j
//   y_j = r_j + gamma^n max_a' Q'(s'_j, a'; theta')  otherwise (truncation bootstraps)
//   theta <- theta - lr grad_theta mean_j l(y_j - Q(s_j, a_j; theta))          (eq. 4.1)
//
// The max over the same network that evaluates it is what over-estimates Q (section 4.2.2);
// double_dqn.h fixes that.
#pragma once

#include "learner/q_learning.h"

namespace wingman::learner {

class Dqn final : public QLearner {
 public:
  using QLearner::QLearner;
  UpdateMetrics Update(const Batch& batch) override;
  const char* name() const override { return "dqn"; }
};

}  // namespace wingman::learner
