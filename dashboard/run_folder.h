// Run folders as a dashboard source: a live tail of the JSON lines a run writes (metrics.jsonl,
// episodes.jsonl, workers.jsonl) and of its world.json, or a replay of a finished run (one whose
// summary.json exists). Every line becomes a plain message fed to the Hub, exactly as if it had
// come over DDS, so a replay draws the same page as the live run did.
//
// A finished run's summary.json gives its test tiers ("test_tiers", written after the rest).
//
// Lines are JSON objects; "type" says what a line is (common/metrics_record.h RecordKind):
//   episode        worker_id, policy_version, env_steps, scenario, outcome, return, length,
//                  min_separation, path ([n,3] flat or [[x,y,z],...]), wall_time
//   worker_status  worker_id, incarnation, pid, wall_time, env_steps, episodes, policy_version,
//                  env_steps_per_s, samples_sent, publish_failures, weights_rejected
//   anything else  learner metrics (common/run_record.h records, "type": "learner" or
//                  "eval"): env_steps, updates, version and wall_time / wall_s (seconds since the
//                  start) are the axes; every other number is a metric, nested objects flattened
//                  as "a.b" ("train": {...} keeps plain names, "eval" records give "eval.<name>"),
//                  and the inbox's workers list gives "worker.<id>.<field>"
#pragma once

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/messages.h"
#include "dashboard/hub.h"

namespace wingman::dashboard {

enum class LineKind { kLearner, kEpisode, kWorkerStatus, kIgnored };

// Converts one line of a run folder and feeds it to `hub` under `run_id`. Throws
// std::invalid_argument (with the offending field) for a line that has the kind's shape wrong.
// `start_time` (seconds since the epoch) turns the learner's "wall_s" (seconds since its start)
// into a wall time.
LineKind ApplyLine(const nlohmann::json& line, const std::string& run_id, Hub& hub,
                   double start_time = 0);

EpisodeSummaryMessage EpisodeFromJson(const nlohmann::json& line, const std::string& run_id);
WorkerStatusMessage WorkerStatusFromJson(const nlohmann::json& line, const std::string& run_id);
// nullopt when the line holds no metric.
std::optional<LearnerMetricsMessage> LearnerMetricsFromJson(const nlohmann::json& line,
                                                            const std::string& run_id,
                                                            double start_time = 0);
nlohmann::json ToJson(const EpisodeSummaryMessage& e, double wall_time);  // an "episode" line
// The same line as text, written directly (floats in their shortest round-trip form, non-finite
// ones as null, as nlohmann writes them): the recorder writes one per episode, hundreds a second.
std::string EpisodeLine(const EpisodeSummaryMessage& e, double wall_time);

// `dir` itself when it is a run folder (has metrics.jsonl, episodes.jsonl or config.yaml), else
// its sub-folders that are, sorted by name.
std::vector<std::filesystem::path> FindRunFolders(const std::filesystem::path& dir);

// Follows one run folder. Poll() reads what was appended since the last call (only complete
// lines; a half-written last line waits for its newline).
class RunFolderTail {
 public:
  RunFolderTail(std::filesystem::path dir, std::string run_id);
  // Returns the number of lines applied; sets the run live until summary.json appears.
  size_t Poll(Hub& hub);
  const std::string& run_id() const { return run_id_; }
  uint64_t bad_lines() const { return bad_lines_; }
  const std::string& last_error() const { return last_error_; }

 private:
  struct File {
    std::filesystem::path path;
    uint64_t offset = 0;
    std::string partial;
  };
  size_t PollFile(File& file, Hub& hub);

  std::filesystem::path dir_;
  std::string run_id_;
  std::vector<File> files_;
  void PollSummary(Hub& hub);

  std::optional<std::filesystem::file_time_type> world_mtime_, summary_mtime_;
  double start_time_ = 0;
  uint64_t bad_lines_ = 0;
  std::string last_error_;
  std::optional<bool> live_;
};

// Polls the run folders under the given paths from a background thread (new sub-folders are
// picked up as they appear), feeding the hub. A run is named after its folder, except that
// `run_id` (when given, with one path that is itself a run folder) names that run, so that it
// meets the same run heard over DDS (`wingman launch` ids are "<folder>-<random hex>").
class RunFolderWatcher {
 public:
  // Draws a run's map when its folder has no world.json (e.g. from its config.yaml); nullopt or
  // an exception (logged) leaves the run without a map.
  using WorldLoader = std::function<std::optional<World>(const std::filesystem::path& run_dir)>;

  RunFolderWatcher(std::vector<std::filesystem::path> paths, Hub& hub, double poll_s,
                   std::string run_id = "", WorldLoader world_loader = nullptr);
  ~RunFolderWatcher();
  RunFolderWatcher(const RunFolderWatcher&) = delete;
  RunFolderWatcher& operator=(const RunFolderWatcher&) = delete;

  void PollOnce();  // also what the thread does every poll_s
  size_t runs() const;

 private:
  std::vector<std::filesystem::path> paths_;
  Hub& hub_;
  double poll_s_;
  std::string run_id_;
  WorldLoader world_loader_;
  std::map<std::filesystem::path, std::unique_ptr<RunFolderTail>> tails_;
  mutable std::mutex mutex_;
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace wingman::dashboard
