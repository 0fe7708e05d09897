// The on-policy learner service (A3C, A2C, PPO over any transport): drains the workers' rollout
// segments from the inbox and hands each to the SegmentTrainer as it arrives.
//   A3C: each segment is one gradient step at once, with the learner's newest weights; its lag
//        (learner version - acting version) is recorded; the new weights go out after each step.
//   A2C / PPO: segments of the current version fill the on-policy batch (others are stale:
//        counted, dropped); a complete batch is one update, then the new version is broadcast
//        and the workers, which stop after their quota of the old version, act again.
// Metrics, periodic held-out evaluations, budgets and the target success rate as in the DQN
// family's service (learner_service.h), with the same options and result.
#pragma once

#include "transport/learner_service.h"

namespace wingman::transport {

struct SegmentServiceResult {
  LearnerServiceResult service;
  uint64_t segments = 0;  // received and handed to the trainer
  uint64_t applied = 0;   // A3C: gradient steps on a segment
  uint64_t queued = 0;    // A2C / PPO: segments that went into an update batch
  uint64_t stale = 0;     // acted with a version the learner no longer uses
  uint64_t rejected = 0;  // did not fit the network
  double mean_lag = 0;    // over the segments received (learner version - acting version)
  uint64_t max_lag = 0;
  nlohmann::json ToJson() const;  // the counters above
};

// options.replay_ratio and weights_every are not used: the on-policy learners consume what
// arrives and broadcast every new version. Training-state checkpoints (save_state) every
// state_every updates, every state_every_s seconds and on every stop; a resumed run continues
// the counters and clock of options.resume (the trainer has restored its own version).
SegmentServiceResult RunSegmentLearnerService(
    const LearnerServiceOptions& options, SegmentTrainer* trainer, LearnerTransport& transport,
    const Evaluator& evaluate, const std::function<void(const nlohmann::json&)>& on_record,
    const std::atomic<bool>& stop);

}  // namespace wingman::transport
