// The worker side of the on-policy family (A3C, A2C, PPO) over the transport: learner::
// OnPolicyActor behind the worker loop's SegmentActor (transport/actor_learner.h), and how many
// segments of a version each worker acts. The maths stays in learner/a3c.h, learner/ppo.h and
// learner/rollout.h; only the wiring is here.
//
// Versions on the wire start at 1 (a worker takes weights newer than the ones it has, 0 = none),
// so wire version = learner version + 1; segments carry the wire version they were acted with.
//   a3c: no limit, every segment is applied as it arrives;
//   a2c: one segment of the current version per worker (the learner gathers one from each);
//   ppo: ceil(ppo.segments_per_update / launch.workers) segments per version, then the worker
//        waits for the next version.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/app_config.h"
#include "learner/rollout.h"
#include "transport/actor_learner.h"

namespace wingman::transport {

// Segments of one version per worker the algorithm asks for (0: no limit, A3C).
uint32_t SegmentsPerVersion(const AppConfig& config);

// Steps of one rollout segment (a3c.rollout_steps, or ppo.rollout_steps for PPO).
int RolloutStepsOf(const AppConfig& config);

// learner::OnPolicyActor on its environments (a worker's EnvBatch) as the worker loop's
// SegmentActor.
class OnPolicySegmentActor final : public SegmentActor {
 public:
  OnPolicySegmentActor(const learner::nn::ActorCriticSpec& spec, VecEnv* env, uint64_t seed,
                       uint32_t worker_id);
  bool Load(const WeightsMessage& w, std::string* why) override;
  void Collect(int steps, RolloutSegment* segment, std::vector<EpisodeEnd>* ended) override;
  std::span<const char* const> outcome_names() const override;

 private:
  VecEnv* env_;
  learner::OnPolicyActor actor_;
  std::string arch_;
};

}  // namespace wingman::transport
