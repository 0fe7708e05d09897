// The acting and learning sides that the worker loops and the learner services drive, so that the
// same loops run the Eigen algorithms (adapted in app/) and, in the transport tests and
// benchmarks, test doubles. The environments the loops step are wingman::VecEnv
// (common/vec_env.h).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/messages.h"
#include "common/vec_env.h"
#include "learner/acting_policy.h"

namespace wingman::transport {

// The acting side of a DQN worker: the shared acting contract (learner/acting_policy.h: greedy
// actions for E environments) that also loads the latest broadcast weights.
class ActingPolicy : public learner::ActingPolicy {
 public:
  // Loads broadcast weights; false (with the reason) when they do not fit this network.
  virtual bool Load(const WeightsMessage& weights, std::string* why) = 0;
};

// The learning side (DQN family, Ape-X style: replay lives in the learner).
class Trainer {
 public:
  virtual ~Trainer() = default;
  virtual void Observe(const TransitionBatch& batch) = 0;  // into the replay buffer
  virtual bool Ready() const = 0;                          // enough in replay to update
  virtual void Update() = 0;                               // one gradient step
  virtual std::vector<float> Params() const = 0;           // flat parameter vector
  virtual std::string Architecture() const = 0;
  // Metrics since the last call (loss, mean Q, epsilon...), name -> value.
  virtual std::vector<std::pair<std::string, double>> TakeMetrics() = 0;
  // Writes a checkpoint of the learner's state into `dir`; returns the file written.
  virtual std::string Checkpoint(const std::string& dir, uint64_t updates) = 0;
};

// The acting side of the on-policy family (A3C, A2C, PPO): samples a ~ pi(.|s) with the loaded
// weights and fills whole rollout segments (app/ adapts learner::OnPolicyActor).
class SegmentActor {
 public:
  virtual ~SegmentActor() = default;
  // Loads broadcast weights (segments are then tagged with weights.version); false (with the
  // reason) when they do not fit this network.
  virtual bool Load(const WeightsMessage& weights, std::string* why) = 0;
  // Acts `steps` steps of its environments and overwrites *segment ([T, E] arrays, bootstrap
  // observation, initial recurrent state, policy_version); appends the episodes that ended.
  virtual void Collect(int steps, RolloutSegment* segment, std::vector<EpisodeEnd>* ended) = 0;
  // The names of the outcome codes of those episodes (its environments' VecEnv::outcome_names).
  virtual std::span<const char* const> outcome_names() const = 0;
};

// What the on-policy learner did with one arriving segment.
enum class SegmentUse {
  kApplied,   // A3C: one gradient step on it, at once
  kQueued,    // A2C / PPO: into the batch of the current version
  kStale,     // A2C / PPO: acted with another version than the learner's; counted, dropped
  kRejected,  // does not fit the network (learner/rollout.h CheckSegment)
};
const char* ToString(SegmentUse use);

// The learning side of the on-policy family. version() is the version the workers tag their
// segments with (the one last broadcast); it grows by one per gradient step (A3C) or batch update.
class SegmentTrainer {
 public:
  virtual ~SegmentTrainer() = default;
  virtual SegmentUse Consume(const RolloutSegment& segment) = 0;
  virtual bool BatchReady() const = 0;  // A2C / PPO: the current version's batch is complete
  virtual void UpdateBatch() = 0;       // A2C / PPO: one update on it (version + 1)
  // The share of the budget done, in [0, 1], before each update: the learning-rate schedule
  // (anneal_lr) follows it, as in one process (learner/on_policy_trainer.cpp).
  virtual void SetProgress(double done) = 0;
  virtual uint64_t version() const = 0;
  virtual std::vector<float> Params() const = 0;
  virtual std::string Architecture() const = 0;
  virtual std::vector<std::pair<std::string, double>> TakeMetrics() = 0;
  virtual std::string Checkpoint(const std::string& dir, uint64_t updates) = 0;
};

}  // namespace wingman::transport
