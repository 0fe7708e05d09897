// Plain messages exchanged between workers and the learner. They mirror idl/wingman.idl; the
// *_dds.* files convert between the two, so that the planner, the environment and the algorithms
// never see a DDS type. The in-process transport passes these structs directly.
// Layout: flat row-major float arrays; shapes in the comments.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wingman {

// One-step transitions for the off-policy learners (DQN family).
struct TransitionBatch {
  std::string run_id;
  uint32_t worker_id = 0;
  uint64_t incarnation = 0;     // changes when the worker restarts (its sequence restarts at 0)
  uint64_t sequence = 0;        // per worker incarnation, +1 per batch: a gap is a lost batch
  uint64_t policy_version = 0;  // weights version the actions were taken with
  uint32_t obs_dim = 0;
  uint32_t count = 0;
  std::vector<float> obs;       // [count, obs_dim]
  std::vector<float> next_obs;  // [count, obs_dim]
  std::vector<int32_t> actions; // [count]
  std::vector<float> rewards;   // [count]
  std::vector<uint8_t> terminal;   // [count] episode ended in a terminal state (goal, collision)
  std::vector<uint8_t> truncated;  // [count] episode cut by the step limit (bootstrap from next_obs)
  // [count], or empty for one-step transitions: m of each n-step transition (1..255; workers
  // with replay.n_step > 1 send R = sum_k gamma^k r_{t+k} over m steps and s_{t+m}).
  std::vector<uint8_t> steps;
};

// T steps of E environments for the on-policy learners (A3C, PPO).
struct RolloutSegment {
  std::string run_id;
  uint32_t worker_id = 0;
  uint64_t incarnation = 0;
  uint64_t sequence = 0;
  uint64_t policy_version = 0;
  uint32_t obs_dim = 0;
  uint32_t steps = 0;  // T
  uint32_t envs = 0;   // E
  std::vector<float> obs;             // [T, E, obs_dim]
  std::vector<int32_t> actions;       // [T, E] discrete actions ...
  std::vector<float> actions_cont;    // [T, E] ... or continuous ones
  std::vector<float> rewards;         // [T, E]
  std::vector<uint8_t> terminal;      // [T, E]
  std::vector<uint8_t> truncated;     // [T, E]
  std::vector<float> behaviour_logp;  // [T, E] log pi_old(a|s)
  std::vector<float> values;          // [T, E] V_old(s)
  std::vector<float> bootstrap_obs;   // [E, obs_dim] observation after the last step
  std::vector<float> initial_state;   // [E, state_dim] recurrent state at the segment start
};

struct WeightsMessage {
  std::string run_id;
  uint64_t version = 0;
  std::string architecture;
  std::vector<float> params;
  std::vector<uint8_t> mac;  // HMAC-SHA256 of the run's learner (transport/weights_auth.h), or empty
};

struct EpisodeSummaryMessage {
  std::string run_id;
  uint32_t worker_id = 0;
  uint64_t policy_version = 0;
  uint64_t env_steps = 0;
  std::string scenario;
  std::string outcome;  // goal | collision_building | collision_master | out_of_map | timeout
  float episode_return = 0;
  uint32_t length = 0;
  float min_separation = 0;
  std::vector<float> path;  // [n, 3]
  // The scenario flown, for the dashboard's world view (empty when the environment has none).
  std::vector<float> planned_path;  // [m, 3] the slave's smoothed FM² global path
  std::vector<float> master_path;   // [k, 3] the first master's FM² path
};

struct WorkerStatusMessage {
  std::string run_id;
  uint32_t worker_id = 0;
  uint64_t incarnation = 0;
  uint64_t pid = 0;
  double wall_time = 0;
  uint64_t env_steps = 0;
  uint64_t episodes = 0;
  uint64_t policy_version = 0;
  double env_steps_per_s = 0;
  uint64_t samples_sent = 0;
  uint64_t publish_failures = 0;  // writes that timed out or failed
  uint64_t weights_rejected = 0;  // weights of another run or architecture
};

struct LearnerMetricsMessage {
  std::string run_id;
  uint64_t version = 0;
  uint64_t updates = 0;
  uint64_t env_steps = 0;
  double wall_time = 0;
  std::vector<std::string> names;
  std::vector<double> values;
};

}  // namespace wingman
