// Keeps the episode summaries and worker heartbeats of a run in its folder (episodes.jsonl,
// workers.jsonl, in the line format run_folder.h reads), so that a finished run replays with its
// return curve, outcome rates, flown paths and workers table. The learner writes metrics.jsonl;
// nobody else receives every episode and heartbeat, so the one dashboard that `wingman launch`
// starts records them (`wingman dashboard --record DIR`); further dashboards stay read-only.
#pragma once

#include <filesystem>
#include <map>
#include <mutex>
#include <string>

#include "common/messages.h"
#include "common/run_dir.h"

namespace wingman::dashboard {

class RunRecorder {
 public:
  // Appends to DIR/episodes.jsonl and DIR/workers.jsonl; heartbeats at most every
  // `status_period_s` per worker. Only messages of `run_id` are kept (empty: any run).
  RunRecorder(const std::filesystem::path& dir, std::string run_id, double status_period_s = 1.0);

  void OnEpisode(const EpisodeSummaryMessage& e, double wall_time);
  void OnWorkerStatus(const WorkerStatusMessage& s, double wall_time);

 private:
  std::string run_id_;
  double status_period_s_;
  JsonlWriter episodes_, workers_;
  std::mutex mutex_;
  std::map<uint32_t, double> last_status_;  // worker -> wall time of its last recorded heartbeat
};

}  // namespace wingman::dashboard
