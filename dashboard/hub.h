// The dashboard's state: one RunModel per run id, fed by any number of sources (DDS subscriber,
// run folders) from any thread, read by the HTTP handlers. Every change becomes a numbered event
// in a bounded log that the server streams to each page (server-sent events); a page that falls
// behind the log gets a fresh snapshot instead.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/messages.h"
#include "dashboard/run_model.h"

namespace wingman::dashboard {

// Where a message came from. One run may be heard both ways (`wingman launch`'s dashboard
// subscribes over DDS and tails the run folder): the first source to deliver a kind of message
// for a run owns that kind, and the other's copies are dropped, so nothing is counted twice.
// Learner metrics prefer the folder (its records also hold the per-worker sample losses and the
// evaluations), so a run with a folder tail ignores them over DDS.
enum class Source { kLive, kFolder };

struct HubEvent {
  uint64_t id = 0;
  std::string type;  // points | run | world | tiers
  std::string data;  // JSON
  // "points" only: the run and the elements of its "p" array (JSON text without the brackets),
  // so that the server can send a burst of them as one event (see MergePoints in server.cpp).
  std::string run, points;
};

class Hub {
 public:
  using Clock = std::function<double()>;  // seconds
  // `clock` drives alive/lost (monotonic); `wall_clock` timestamps messages that carry no time.
  explicit Hub(ModelOptions options, Clock clock = SteadySeconds, Clock wall_clock = WallSeconds,
               size_t max_events = 8192);

  void OnLearnerMetrics(const LearnerMetricsMessage& m, Source source = Source::kLive);
  void OnEpisode(const EpisodeSummaryMessage& e, std::optional<double> wall = std::nullopt,
                 Source source = Source::kLive);
  void OnWorkerStatus(const WorkerStatusMessage& s, Source source = Source::kLive);
  // A run folder tail follows `run_id` (its learner metrics come from the folder).
  void AddFolderRun(const std::string& run_id);
  uint64_t dropped_duplicates() const;
  void SetWorld(const std::string& run_id, World world);
  void SetLive(const std::string& run_id, bool live);
  // A finished run's test tiers (summary.json "test_tiers"); announced when they change.
  void SetTestTiers(const std::string& run_id, const nlohmann::json& tiers);

  // Events after `after`, waiting up to `timeout` for one. *stale is set when `after` has already
  // left the bounded log (the caller should resend a snapshot).
  std::vector<HubEvent> WaitEvents(uint64_t after, std::chrono::milliseconds timeout, bool* stale);
  uint64_t last_event_id() const;

  // All runs, and the id of the last event they include.
  nlohmann::json Snapshot(uint64_t* last_event) const;
  // Workers tables (alive/lost re-evaluated now) and, for runs whose recent episodes changed since
  // `sent` (run -> version, updated), the recent flown paths.
  nlohmann::json Tick(std::map<std::string, uint64_t>* sent);
  std::string Prometheus();
  std::vector<std::string> RunIds() const;

  // Wakes every waiter; WaitEvents returns at once from now on.
  void Stop();
  bool stopped() const;

  static double SteadySeconds();
  static double WallSeconds();

 private:
  RunModel& Run(const std::string& id);  // mutex_ held; creates and announces new runs
  bool Accept(const std::string& run, int kind, Source source);  // mutex_ held
  void Publish(std::string type, std::string data);              // mutex_ held
  void PublishPoints(const std::string& run, const std::vector<PointUpdate>& points);

  const ModelOptions options_;
  const Clock clock_, wall_clock_;
  const size_t max_events_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, RunModel> runs_;
  std::map<std::string, double> start_anchor_;           // run -> wall time of its learner's start
  std::map<std::pair<std::string, int>, Source> owner_;  // (run, message kind) -> source
  std::map<std::string, bool> folder_runs_;
  uint64_t dropped_ = 0;
  std::deque<HubEvent> events_;
  uint64_t next_id_ = 1;
  bool stopped_ = false;
};

}  // namespace wingman::dashboard
