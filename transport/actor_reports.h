// What an actor loop (off-policy batches or on-policy segments) tells the rest of the run besides
// its samples: a heartbeat (WorkerStatusMessage) every period, and one summary per finished
// episode. Both loops send the same records through these.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "transport/actor_learner.h"
#include "transport/transport.h"

namespace wingman::transport {

struct WorkerLoopStats;

// Env steps per second over the last one to two periods. A status sent between two periods (a
// write retried under back-pressure) reports the recent rate, not the rate over the milliseconds
// since the status before it.
class StepRate {
 public:
  using Clock = std::chrono::steady_clock;
  StepRate(double period_s, Clock::time_point now);
  double At(Clock::time_point now, uint64_t steps);

 private:
  struct Mark {
    Clock::time_point at;
    uint64_t steps = 0;
  };
  double period_s_;
  Mark older_, newer_;  // newer_ moves on once a period old; the rate counts from older_
};

struct ActorIdentity {
  std::string run_id;
  uint32_t worker_id = 0;
  uint64_t incarnation = 0;
  double heartbeat_s = 0.25;
  uint32_t path_points = 32;  // flown, planned and master paths downsampled to this many points
};

class ActorReports {
 public:
  using Clock = StepRate::Clock;
  // outcome_names: the environment's (VecEnv::outcome_names); they name the summaries' outcomes.
  ActorReports(const ActorIdentity& id, std::span<const char* const> outcome_names,
               WorkerTransport& transport);
  // A status now (counted in stats.publish_failures when it cannot be written).
  void Status(WorkerLoopStats& stats);
  // A status when a heartbeat period has passed since the last one; true when one was sent.
  bool StatusIfDue(WorkerLoopStats& stats);
  // One summary per finished episode; the episode's scenario and paths are moved out of `end`.
  // Throws std::out_of_range for an outcome code the environment did not name.
  void Episode(EpisodeEnd& end, uint64_t policy_version, WorkerLoopStats& stats);

 private:
  ActorIdentity id_;
  std::span<const char* const> outcome_names_;
  WorkerTransport& transport_;
  StepRate rate_;
  Clock::time_point last_status_;
};

// Downsamples a flown path [n, 3] to at most max_points points, keeping the first and the last.
std::vector<float> DownsamplePath(const std::vector<float>& path, uint32_t max_points);

}  // namespace wingman::transport
