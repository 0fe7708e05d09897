// The dashboard's model of one training run, fed by plain messages (common/messages.h) from any
// source: the DDS subscriber (dashboard_dds.cpp), a live tail of a run folder, or a replay.
// It keeps every curve the page draws (points over env steps and wall time), the rolling episode
// statistics, the workers table with alive/lost from an injected clock, and the last flown paths.
// No DDS, no HTTP, no threads: the Hub serialises access.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/messages.h"

namespace wingman::dashboard {

inline constexpr int64_t kNoWorker = -1;

// A curve: a metric name, optionally per worker.
struct SeriesKey {
  std::string name;
  int64_t worker = kNoWorker;
  auto operator<=>(const SeriesKey&) const = default;
};

struct Point {
  double env_steps = 0;  // x axis 1
  double wall_time = 0;  // x axis 2: seconds since the epoch
  double value = 0;
};

struct PointUpdate {
  SeriesKey key;
  Point point;
};

struct WorkerRow {
  uint32_t worker_id = 0;
  bool lost = false;
  uint64_t times_lost = 0;
  double last_seen = 0;  // dashboard clock (seconds) at the last heartbeat
  WorkerStatusMessage status;
  // Env steps per second from the heartbeats' counters over the last ModelOptions::rate_window_s:
  // (steps_last - steps_first) / (time_last - time_first). The rate a heartbeat itself carries
  // covers only the time since the worker's previous heartbeat, and is 0 for those it sends while
  // a write is held back by the learner, which under back-pressure are most of them.
  double env_steps_per_s = 0;
  std::deque<std::pair<double, uint64_t>> beats;  // (heartbeat time, env steps), oldest first
  uint64_t policy_lag = 0;  // learner version - worker's policy version
  // From the learner's per-worker metrics (names "worker.<id>.<name>"), when it sends them.
  std::optional<double> samples_lost, samples_rejected;
};

struct EpisodeRecord {
  EpisodeSummaryMessage episode;
  double wall_time = 0;
};

// The world drawn under the flown paths: buildings as boxes, the master's and the planned path.
struct WorldBox {
  double x0, y0, z0, x1, y1, z1;  // cell coordinates (see planner/voxel_map.h)
};
struct World {
  int nx = 0, ny = 0, nz = 0;
  double cell_size = 1.0;
  std::vector<WorldBox> buildings;
  std::vector<std::vector<float>> master_paths;  // each [n, 3]
  std::vector<float> planned_path;               // [n, 3] the slave's global path
};

struct ModelOptions {
  size_t window = 100;          // episodes in the rolling statistics
  size_t recent_episodes = 12;  // flown paths kept
  size_t max_points = 20000;    // per series
  double lost_after_s = 3.0;
  double rate_window_s = 5.0;  // heartbeats the workers' env steps/s is measured over
  // Episode curves get at most one point per this many seconds of wall time (0: one per
  // episode): each point holds the mean return, length and the smallest separation of the
  // episodes since the previous one, and the rolling statistics as they stand. Hundreds of
  // episodes per second would otherwise cost the dashboard (and the page) a point each.
  double episode_point_period_s = 0;
};

// Outcome classes for the rates (collision_building and collision_master are both collisions).
const char* OutcomeClass(const std::string& outcome);  // goal|collision|timeout|out_of_map|other

class RunModel {
 public:
  RunModel(std::string run_id, ModelOptions options);

  // Each On* returns the points it appended. `now` is the dashboard clock (seconds, monotonic);
  // `wall` the time the page plots for messages that carry none (episodes).
  std::vector<PointUpdate> OnLearnerMetrics(const LearnerMetricsMessage& m);
  std::vector<PointUpdate> OnEpisode(const EpisodeSummaryMessage& e, double wall);
  std::vector<PointUpdate> OnWorkerStatus(const WorkerStatusMessage& s, double now);
  void SetWorld(World world);
  // The test tiers of a finished run (summary.json "test_tiers"); kept in the compact form the
  // page draws: tier, description, episodes, success_rate, ci95, baselines.
  void SetTestTiers(const nlohmann::json& tiers);

  // Re-evaluates alive/lost at `now`; returns true if any worker changed state.
  bool UpdateLiveness(double now);
  // A live sample of worker `id` other than a heartbeat (an episode): the worker is heard of now.
  // Only a worker already known from its heartbeats counts, so that a folder replay or an episode
  // alone never creates a live row.
  void Heard(uint32_t worker_id, double now);
  // A replayed (finished) run has no liveness: its workers show "ended".
  void set_live(bool live) { live_ = live; }
  bool live() const { return live_; }

  const std::string& run_id() const { return run_id_; }
  const std::map<SeriesKey, std::vector<Point>>& series() const { return series_; }
  const std::map<uint32_t, WorkerRow>& workers() const { return workers_; }
  const std::deque<EpisodeRecord>& recent() const { return recent_; }
  const std::optional<World>& world() const { return world_; }
  const nlohmann::json& test_tiers() const { return test_tiers_; }
  uint64_t episodes() const { return episodes_; }
  const std::map<std::string, uint64_t>& outcome_counts() const { return outcome_counts_; }
  // Rolling statistics over the last `window` episodes.
  double return_mean() const;
  double return_std() const;
  double rate(const std::string& outcome_class) const;
  uint64_t learner_version() const { return learner_version_; }
  double env_steps() const { return env_steps_; }
  double workers_env_steps_per_s() const { return total_env_steps_per_s_; }
  // The latest value of every run-level series (learner metrics and episode statistics).
  std::map<std::string, double> Latest() const;
  uint64_t recent_version() const { return recent_version_; }
  // The latest value of each learner metric: run-level, and per worker ("worker.<id>.<name>").
  const std::map<std::string, double>& learner_latest() const { return learner_latest_; }
  const std::map<std::pair<uint32_t, std::string>, double>& worker_learner_latest() const {
    return worker_learner_latest_;
  }

  nlohmann::json WorkersJson(double now) const;
  nlohmann::json RecentJson() const;
  nlohmann::json Snapshot(double now) const;  // everything, for a page that (re)connects

 private:
  void Append(const SeriesKey& key, const Point& p, std::vector<PointUpdate>* out);

  std::string run_id_;
  ModelOptions options_;
  bool live_ = true;
  std::map<SeriesKey, std::vector<Point>> series_;
  std::map<uint32_t, WorkerRow> workers_;
  std::deque<EpisodeRecord> recent_;
  uint64_t recent_version_ = 0;
  std::optional<World> world_;
  nlohmann::json test_tiers_ = nlohmann::json::array();
  // Rolling window: returns and outcome classes of the last `window` episodes.
  std::deque<std::pair<double, std::string>> window_;
  double window_sum_ = 0, window_sum_sq_ = 0;
  // The episodes since the last point of the episode curves (episode_point_period_s).
  struct EpisodeBucket {
    int64_t count = 0;
    double return_sum = 0, length_sum = 0, min_separation = 0;
    double last_wall = -1e300;  // wall time of the last point
  } bucket_;
  std::map<std::string, size_t> window_counts_;
  std::map<std::string, uint64_t> outcome_counts_;
  uint64_t episodes_ = 0;
  uint64_t learner_version_ = 0;
  double env_steps_ = 0;
  std::optional<std::pair<double, double>> last_updates_;  // (updates, wall) for updates/s
  bool learner_sends_rate_ = false;   // it sends "updates_per_s" itself: nothing to derive
  double total_env_steps_per_s_ = 0;  // sum over the alive workers' heartbeats
  std::map<std::string, double> learner_latest_;
  std::map<std::pair<uint32_t, std::string>, double> worker_learner_latest_;
};

nlohmann::json ToJson(const World& world);
// The page's form of summary.json's "test_tiers" (entries that are not tier objects are skipped).
nlohmann::json CompactTestTiers(const nlohmann::json& tiers);
World WorldFromJson(const nlohmann::json& j);  // throws std::invalid_argument on a bad shape

}  // namespace wingman::dashboard
