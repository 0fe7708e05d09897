// The acting side of A3C and PPO, and the segment layout both learners read.
//
// OnPolicyActor samples a ~ pi(.|s) for E environments with its copy of the weights, carries the
// LSTM state across steps (zeroed where an episode ended) and fills a RolloutSegment
// (common/messages.h) of T steps: observations, actions, log pi_old(a|s), V_old(s), rewards,
// terminal/truncated flags, the observation after the last step, the state at the segment's start
// and the policy version it acted with. Acting and learning only meet through RolloutSegment
// (learner -> actor: a flat parameter vector and its version), so the same actor runs in one
// process or in a DDS worker.
//
// Step limits: a truncated step is treated as terminal by the learners (no bootstrap from the cut
// episode's last state; RolloutSegment carries no value for it). advantage.h can bootstrap there
// once the segment carries those values.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "common/messages.h"
#include "common/vec_env.h"
#include "learner/nn/actor_critic.h"

namespace wingman::learner {

class OnPolicyActor {
 public:
  OnPolicyActor(const nn::ActorCriticSpec& spec, VecEnv* env, uint64_t seed,
                uint32_t worker_id = 0);
  // Throws std::invalid_argument on a size mismatch.
  void SetWeights(std::span<const float> params, uint64_t version);
  // Acts `steps` steps and overwrites *segment; appends the episodes that ended to *ended (if
  // not null). The first call resets the environments.
  void Collect(int steps, RolloutSegment* segment, std::vector<EpisodeEnd>* ended = nullptr);
  uint64_t version() const { return version_; }
  const nn::ActorCritic& network() const { return net_; }

 private:
  nn::ActorCritic net_;
  VecEnv* env_;
  std::mt19937_64 rng_;
  uint32_t worker_id_;
  uint64_t version_ = 0, sequence_ = 0;
  bool started_ = false;
  nn::MatrixXf state_;  // [S, E] recurrent state entering the next step
  std::vector<int32_t> actions_;
};

// A segment as network inputs: T + 1 steps (the T acted ones, then the bootstrap observation),
// so one Forward gives V(s_0..s_T) and carries the LSTM state through to s_T.
struct SegmentInputs {
  int steps = 0;               // T (the tensors hold T + 1)
  int envs = 0;                // E
  nn::MatrixXf obs;            // [obs_dim, (T+1)*E]
  std::vector<uint8_t> reset;  // [(T+1)*E] reset[t*E+e] = episode of e ended at step t-1
  nn::MatrixXf state0;         // [S, E]
};

// Empty if `segment` fits the network (sizes, finite values, actions in range), else why not.
std::string CheckSegment(const RolloutSegment& segment, const nn::ActorCriticSpec& spec);
// Fills *inputs from a checked segment.
void MakeSegmentInputs(const RolloutSegment& segment, int state_dim, SegmentInputs* inputs);

// log pi(a_j|s_j) for the first actions.size() columns of logits [A, N].   -> out [n]
void LogProbOfActions(const nn::ConstMatRef& logits, std::span<const int32_t> actions,
                      std::span<float> out);

}  // namespace wingman::learner
