// The environment contract of the trainers, the evaluators and the worker loops: E environments
// stepped at once with auto-reset (EnvPool style), the buffers owned by the environment.
// worker::EnvBatch is the UAV task's; transport::DummyEnv (no physics) serves the transport tests
// and benchmarks, and the learner tests have toy MDPs. It lives in common/ so that the learner and
// the transport use it without depending on the worker library, and it names no UAV outcome: the
// environment names its own (outcome_names).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace wingman {

// One finished episode, as TakeEnded reports it.
struct EpisodeEnd {
  int env = 0;                // the environment it ran in, [0, E)
  int outcome = 0;            // the environment's outcome code, an index into outcome_names()
  bool success = false;       // the task was solved: what success rates count
  float episode_return = 0;   // sum of rewards
  uint32_t length = 0;        // steps
  float min_separation = -1;  // smallest distance to another aircraft (< 0: not reported)
  // For the episode summaries a worker publishes; empty where the environment has none.
  std::string scenario;             // the scenario's name (the UAV env: its conflict place)
  std::vector<float> path;          // [n, 3] flown positions
  std::vector<float> planned_path;  // [m, 3] the path the flight was planned along
  std::vector<float> master_path;   // [k, 3] the first other aircraft's path
};

class VecEnv {
 public:
  virtual ~VecEnv() = default;
  virtual int num_envs() const = 0;
  virtual int obs_dim() const = 0;
  virtual int num_actions() const = 0;
  // The name of each outcome code, indexed by code (string literals: they outlive the env).
  // Code 0 means "not ended" and no EpisodeEnd carries it, so per-outcome counts and metrics
  // cover codes 1 .. size - 1, under these names.
  virtual std::span<const char* const> outcome_names() const = 0;
  // Starts every environment's first episode (writes obs()).
  virtual void Reset() = 0;
  // actions: [E]. Afterwards reward/terminal/truncated describe this step. An environment whose
  // episode ended in it was reset: obs() holds its new first observation and next_obs(e) the
  // last one of the finished episode.
  virtual void Step(std::span<const int32_t> actions) = 0;
  virtual const float* obs() const = 0;            // [E, obs_dim] = column-major [obs_dim, E]
  virtual const float* next_obs(int e) const = 0;  // [obs_dim]: s' of env e's last transition
  virtual const float* reward() const = 0;         // [E]
  virtual const uint8_t* terminal() const = 0;     // [E] ended in a terminal state: no bootstrap
  virtual const uint8_t* truncated() const = 0;    // [E] cut by the step limit: bootstrap
  // Appends the episodes that ended since the last call, in environment order within a step:
  // called after every Step, those of that step, one per env whose terminal or truncated is set.
  virtual void TakeEnded(std::vector<EpisodeEnd>* out) = 0;
  // Demonstrations: an environment that has a teacher flies each episode by the teacher's
  // actions with probability `fraction`, drawn when the episode begins, and writes them over
  // actions[e] for those episodes. Called between choosing the actions and Step, so that the
  // transitions carry the actions flown. The default has no teacher and keeps the actions.
  virtual void Guide(double fraction, std::span<int32_t> actions) {
    (void)fraction;
    (void)actions;
  }
};

}  // namespace wingman
