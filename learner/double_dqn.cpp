#include "learner/double_dqn.h"

namespace wingman::learner {

UpdateMetrics DoubleDqn::Update(const Batch& batch) {
  if (!BatchIsFinite(batch)) return Reject();
  const int B = batch.size;
  td_target_.resize(B);

  const auto q_both = online_.Forward(batch.states);                // Q([s | s'], .; theta)  [A, 2B]
  const auto q = q_both.leftCols(B);                                 // Q(s_j, .; theta)       [A, B]
  const auto q_next_online = q_both.rightCols(B);                    // Q(s'_j, .; theta)      [A, B]
  const auto q_next_target = target_.Forward(batch.next_obs());     // Q'(s'_j, .; theta')    [A, B]
  for (int j = 0; j < B; ++j) {
    Eigen::Index a_star;
    q_next_online.col(j).maxCoeff(&a_star);                          // argmax_a Q(s'_j, a)
    td_target_[j] = reward_scale_ * batch.rewards[j] +
                    Discount(batch.nsteps[j]) * (1.0f - batch.terminal[j]) * q_next_target(a_star, j);
  }
  return TdStep(batch, q, td_target_);
}

}  // namespace wingman::learner
