// Hand-made transition batches for the transport tests.
#pragma once

#include "common/messages.h"

namespace wingman::transport::testing {

inline TransitionBatch MakeBatch(const std::string& run_id, uint32_t worker, uint64_t sequence,
                                 uint32_t count = 4, uint32_t obs_dim = 3,
                                 uint64_t incarnation = 1) {
  TransitionBatch b;
  b.run_id = run_id;
  b.worker_id = worker;
  b.incarnation = incarnation;
  b.sequence = sequence;
  b.policy_version = 0;
  b.obs_dim = obs_dim;
  b.count = count;
  for (uint32_t i = 0; i < count * obs_dim; ++i) {
    b.obs.push_back(0.1f * i);
    b.next_obs.push_back(0.1f * i + 0.05f);
  }
  for (uint32_t i = 0; i < count; ++i) {
    b.actions.push_back(static_cast<int32_t>(i % 2));
    b.rewards.push_back(1.0f * i);
    b.terminal.push_back(i + 1 == count);
    b.truncated.push_back(0);
  }
  return b;
}

}  // namespace wingman::transport::testing
