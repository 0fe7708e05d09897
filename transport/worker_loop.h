// The worker process loop (Ape-X actor): step E environments with the latest weights, act
// epsilon-greedy, publish transitions in batches tagged with worker id, incarnation, policy version
// and sequence number, a heartbeat every heartbeat_s, and one summary per finished episode.
// Transport- and environment-agnostic: the same loop runs over DDS or in-process, on the UAV env or
// the DummyEnv.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "transport/actor_learner.h"
#include "transport/actor_reports.h"
#include "transport/transport.h"

namespace wingman::transport {

struct WorkerLoopOptions {
  uint32_t worker_id = 0;
  uint64_t incarnation = 0;  // e.g. the process start time in ns
  std::string run_id;
  std::vector<float> epsilon = {0.1f};  // [E] per environment (Ape-X: eps_i), or one for all
  double epsilon_decay = 0;  // eq. 6.8: eps <- max(eps_min, eps (1 - beta)) per finished episode
  double epsilon_min = 0.05;
  double demo_fraction = 0;  // share of episodes the env's teacher flies (VecEnv::Guide)
  uint32_t batch_transitions = 64;
  double heartbeat_s = 0.25;
  uint64_t max_env_steps = 0;  // stop after this many env steps (0: until stopped)
  uint32_t path_points = 32;   // flown path downsampled to at most this many points
  bool act_randomly = false;   // transport-only runs: no policy inference
  // n-step returns computed here, as Ape-X actors do (replay.n_step; 1: one-step transitions).
  int n_step = 1;
  double gamma = 0.95;         // discount of the n-step return (dqn.gamma)
  uint64_t seed = 1;
};

struct WorkerLoopStats {
  uint64_t env_steps = 0;
  uint64_t episodes = 0;
  uint64_t batches_sent = 0;
  uint64_t publish_failures = 0;  // samples given up on (only when stopping)
  uint64_t publish_retries = 0;   // writes that timed out under back-pressure and were retried
  uint64_t weights_loaded = 0;
  uint64_t weights_rejected = 0;  // wrong architecture (other runs are filtered by the transport)
  uint64_t policy_version = 0;
  uint64_t learner_waits = 0;  // times the loop paused because no learner was connected
  uint64_t segments_sent = 0;  // on-policy workers
  uint64_t version_waits = 0;  // on-policy: times the quota of a version was sent and it waited
  double version_wait_s = 0;   // ... and the seconds spent waiting for the next version
};

// The on-policy worker (A3C, A2C, PPO): acts segments of `rollout_steps` steps with the latest
// weights and publishes each whole. segments_per_version = 0 (A3C): act on, loading newer weights
// between segments; k > 0 (A2C, PPO): after k segments of a version, wait (heartbeating) for the
// next one instead of acting with weights the learner will not use.
struct SegmentLoopOptions {
  uint32_t worker_id = 0;
  uint64_t incarnation = 0;
  std::string run_id;
  int rollout_steps = 128;
  uint32_t segments_per_version = 0;
  double heartbeat_s = 0.25;
  uint64_t max_env_steps = 0;
  uint32_t path_points = 32;
};

// Runs until `stop` is set or max_env_steps is reached. `policy` may be null when act_randomly.
WorkerLoopStats RunWorkerLoop(const WorkerLoopOptions& options, VecEnv& env, ActingPolicy* policy,
                              WorkerTransport& transport, const std::atomic<bool>& stop);

// Runs until `stop` is set or max_env_steps is reached; acts only once weights arrived.
WorkerLoopStats RunSegmentWorkerLoop(const SegmentLoopOptions& options, SegmentActor& actor,
                                     WorkerTransport& transport, const std::atomic<bool>& stop);

}  // namespace wingman::transport
