// The launcher's half of the stall defence. The learner marks a worker "stalled" in its metrics
// records (inbox.workers[].state, transport/learner_inbox.h) when the worker's transitions or
// segments have stopped arriving, even while its heartbeats go on; the launcher, which sees only
// processes, then restarts that worker's process (Supervisor::RestartWorker): a new process has
// a new DDS participant, new shared-memory ports and a new incarnation, and takes its id back
// once the old owner is silent (learner_inbox.h).
//
// StallWatch decides which workers to restart from the newest learner record:
//   - a worker the record shows stalled whose reported pid is the running process: restart it,
//     once per process;
//   - a worker the record shows stalled under another pid (the process that stalled, already
//     replaced) whose running process has not been heard of for unheard_after_s since its start:
//     restart it again, once per process (the replacement did not get through either);
//   - nothing while the records are stale (the learner wrote none for record_fresh_s): a learner
//     that stopped writing its records is no judge of its workers.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "launch/supervisor.h"

namespace wingman::launch {

struct StallWatchOptions {
  double unheard_after_s = 120;  // a replacement not heard of for this long is restarted again
  double record_fresh_s = 10;    // records unchanged for this long (launcher clock) are stale

  bool IsValid(std::string* why) const;
};

struct StallVerdict {
  uint32_t id = 0;
  std::string reason;  // for the log
};

class StallWatch {
 public:
  explicit StallWatch(StallWatchOptions options = {});

  // `record`: the newest learner metrics record ("type": "learner"; null before the first);
  // `running`: the supervisor's running workers; `now_s`: the supervisor's clock.
  std::vector<StallVerdict> Check(const nlohmann::json& record,
                                  const std::map<uint32_t, Supervisor::RunningWorker>& running,
                                  double now_s);

 private:
  const StallWatchOptions options_;
  double record_wall_s_ = -1;  // wall_s of the newest record seen
  double record_seen_s_ = 0;   // when it was first seen (launcher clock)
  std::set<pid_t> acted_;      // processes already restarted for a stall
};

}  // namespace wingman::launch
