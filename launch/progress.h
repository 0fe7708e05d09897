// The launcher's progress line, read from the run's metrics.jsonl: the newest learner record
// ("type": "learner") and the newest evaluation ("type": "eval").
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace wingman::launch {

struct Progress {
  nlohmann::json learner, eval;  // null until the first record of that type
};

// Reads the whole file; a line that does not parse (being written) is skipped, records already
// in `progress` stay unless a newer one is found.
void ReadProgress(const std::filesystem::path& metrics_file, Progress* progress);

// One line, starting with "\r" (it overwrites the previous one on a terminal): before the first
// learner record, "starting ..."; then env steps, updates, episodes, success rates, workers alive
// out of `workers`, those stalled (when any), `restarts` (the supervisor's worker restarts) and the
// learner's lost batches.
std::string FormatProgress(const Progress& progress, double wall_s, uint32_t workers,
                           uint64_t restarts);

// What the launcher shows while the run goes on: the dashboard's URL once it is known
// (AnnounceDashboard, launch/run_children.h), and the progress line on stderr at most once a
// second, its wall time counted from construction.
class RunDisplay {
 public:
  RunDisplay(const std::filesystem::path& run_dir, uint32_t workers, bool open_browser);
  // Called by the supervisor's on_poll hook.
  void Poll(bool dashboard_running, uint64_t worker_restarts);
  // The records read by the last Poll.
  const Progress& progress() const { return progress_; }

 private:
  using Clock = std::chrono::steady_clock;
  const std::filesystem::path metrics_file_, dashboard_url_file_;
  const uint32_t workers_;
  const bool open_browser_;
  const Clock::time_point t0_ = Clock::now();
  Clock::time_point last_ = Clock::now();
  Progress progress_;
  std::string dashboard_url_;
};

}  // namespace wingman::launch
