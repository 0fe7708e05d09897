#include "learner/dqn.h"

namespace wingman::learner {

UpdateMetrics Dqn::Update(const Batch& batch) {
  if (!BatchIsFinite(batch)) return Reject();
  const int B = batch.size;
  td_target_.resize(B);

  // Target network on s'_j: the max over its own estimates.
  const auto q_next_target = target_.Forward(batch.next_obs());  // Q'(s'_j, .)   [A, B]
  for (int j = 0; j < B; ++j) {
    const float q_next = q_next_target.col(j).maxCoeff();       // max_a' Q'(s'_j, a')
    td_target_[j] = reward_scale_ * batch.rewards[j] +
                    Discount(batch.nsteps[j]) * (1.0f - batch.terminal[j]) * q_next;
  }

  const auto q = online_.Forward(batch.obs());  // Q(s_j, .; theta)   [A, B]
  return TdStep(batch, q, td_target_);
}

}  // namespace wingman::learner
