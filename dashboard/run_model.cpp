#include "dashboard/run_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wingman::dashboard {

using nlohmann::json;

const char* OutcomeClass(const std::string& outcome) {
  if (outcome == "goal") return "goal";
  if (outcome.rfind("collision", 0) == 0) return "collision";
  if (outcome == "timeout") return "timeout";
  if (outcome == "out_of_map") return "out_of_map";
  return "other";
}

namespace {

constexpr const char* kRateClasses[] = {"goal", "collision", "timeout", "out_of_map"};

// "worker.<id>.<name>" -> (id, name); the learner's per-worker figures.
bool ParseWorkerMetric(const std::string& full, int64_t* worker, std::string* name) {
  constexpr std::string_view kPrefix = "worker.";
  if (full.compare(0, kPrefix.size(), kPrefix) != 0) return false;
  const size_t dot = full.find('.', kPrefix.size());
  if (dot == std::string::npos || dot == kPrefix.size() || dot + 1 >= full.size()) return false;
  int64_t id = 0;
  for (size_t i = kPrefix.size(); i < dot; ++i) {
    if (full[i] < '0' || full[i] > '9') return false;
    id = id * 10 + (full[i] - '0');
    if (id > 0xffffffffLL) return false;
  }
  *worker = id;
  *name = full.substr(dot + 1);
  return true;
}

json PathJson(const std::vector<float>& path) {
  json out = json::array();
  for (float v : path) out.push_back(std::isfinite(v) ? json(v) : json(nullptr));
  return out;
}

}  // namespace

RunModel::RunModel(std::string run_id, ModelOptions options)
    : run_id_(std::move(run_id)), options_(options) {
  if (options_.window == 0) throw std::invalid_argument("dashboard window must be >= 1, got 0");
  if (options_.max_points < 4) {
    throw std::invalid_argument("dashboard max_points must be >= 4, got " +
                                std::to_string(options_.max_points));
  }
}

void RunModel::Append(const SeriesKey& key, const Point& p, std::vector<PointUpdate>* out) {
  if (!std::isfinite(p.value)) return;  // NaN/inf cannot be plotted; Latest() keeps finite ones
  auto& points = series_[key];
  points.push_back(p);
  if (points.size() > options_.max_points) {
    // Thin 2:1, keeping the newest point, so long runs keep their whole history at lower density.
    std::vector<Point> thinned;
    thinned.reserve(points.size() / 2 + 1);
    for (size_t i = 0; i + 1 < points.size(); i += 2) thinned.push_back(points[i]);
    thinned.push_back(points.back());
    points.swap(thinned);
  }
  out->push_back({key, p});
}

std::vector<PointUpdate> RunModel::OnLearnerMetrics(const LearnerMetricsMessage& m) {
  std::vector<PointUpdate> out;
  learner_version_ = std::max(learner_version_, m.version);
  env_steps_ = std::max(env_steps_, static_cast<double>(m.env_steps));
  const double x = static_cast<double>(m.env_steps);
  const size_t n = std::min(m.names.size(), m.values.size());
  for (size_t i = 0; i < n; ++i) {
    int64_t worker = kNoWorker;
    std::string name;
    if (ParseWorkerMetric(m.names[i], &worker, &name)) {
      auto& row = workers_[static_cast<uint32_t>(worker)];
      row.worker_id = static_cast<uint32_t>(worker);
      if (name == "lost_batches" || name == "samples_lost") row.samples_lost = m.values[i];
      if (name == "rejected" || name == "samples_rejected") row.samples_rejected = m.values[i];
      worker_learner_latest_[{row.worker_id, name}] = m.values[i];
      // Only the sample losses become curves: the rest (pid, lag, rates) the heartbeats carry.
      if (name != "lost_batches" && name != "samples_lost" && name != "rejected" &&
          name != "samples_rejected") {
        continue;
      }
    } else {
      name = m.names[i];
      learner_latest_[name] = m.values[i];
    }
    if (name == "updates_per_s") learner_sends_rate_ = true;
    Append({name, worker}, {x, m.wall_time, m.values[i]}, &out);
  }
  // Learner updates per second, from consecutive messages, when the learner does not send it.
  // (Records without an update count, such as evaluations, say nothing about the rate.)
  if (!learner_sends_rate_ && m.updates > 0) {
    const double updates = static_cast<double>(m.updates);
    if (last_updates_ && m.wall_time > last_updates_->second && updates >= last_updates_->first) {
      const double rate = (updates - last_updates_->first) / (m.wall_time - last_updates_->second);
      Append({"updates_per_s", kNoWorker}, {x, m.wall_time, rate}, &out);
      learner_latest_["updates_per_s"] = rate;
    }
    last_updates_ = {updates, m.wall_time};
  }
  return out;
}

std::vector<PointUpdate> RunModel::OnEpisode(const EpisodeSummaryMessage& e, double wall) {
  std::vector<PointUpdate> out;
  ++episodes_;
  const std::string cls = OutcomeClass(e.outcome);
  ++outcome_counts_[e.outcome];
  const double ret = static_cast<double>(e.episode_return);
  window_.emplace_back(ret, cls);
  window_sum_ += ret;
  window_sum_sq_ += ret * ret;
  ++window_counts_[cls];
  while (window_.size() > options_.window) {
    const auto& [old_ret, old_cls] = window_.front();
    window_sum_ -= old_ret;
    window_sum_sq_ -= old_ret * old_ret;
    --window_counts_[old_cls];
    window_.pop_front();
  }
  // The x axis is the run's env steps: this worker's count plus the others' last known counts.
  auto& row = workers_[e.worker_id];
  row.worker_id = e.worker_id;
  row.status.env_steps = std::max(row.status.env_steps, e.env_steps);
  // (Not the learner's count: a replay reads the learner's records before the episodes.)
  double total = 0;
  for (const auto& [id, w] : workers_) total += static_cast<double>(w.status.env_steps);
  env_steps_ = std::max(env_steps_, total);
  const double x = total;

  EpisodeBucket& b = bucket_;
  const double sep = static_cast<double>(e.min_separation);
  b.min_separation = b.count == 0 ? sep : std::min(b.min_separation, sep);
  ++b.count;
  b.return_sum += ret;
  b.length_sum += static_cast<double>(e.length);
  if (wall - b.last_wall >= options_.episode_point_period_s) {
    const double n = static_cast<double>(b.count);
    Append({"episode_return", kNoWorker}, {x, wall, b.return_sum / n}, &out);
    Append({"return_mean", kNoWorker}, {x, wall, return_mean()}, &out);
    Append({"return_std", kNoWorker}, {x, wall, return_std()}, &out);
    for (const char* c : kRateClasses) Append({std::string("rate_") + c, kNoWorker}, {x, wall, rate(c)}, &out);
    Append({"episode_length", kNoWorker}, {x, wall, b.length_sum / n}, &out);
    Append({"min_separation", kNoWorker}, {x, wall, b.min_separation}, &out);
    b = EpisodeBucket{};
    b.last_wall = wall;
  }

  if (options_.recent_episodes > 0) {
    recent_.push_back({e, wall});
    while (recent_.size() > options_.recent_episodes) recent_.pop_front();
    ++recent_version_;
  }
  return out;
}

namespace {

// Env steps per second over the heartbeats of the last `window_s` (at least the last two).
// A new incarnation or a counter that went back (a restarted worker) starts the window anew.
double HeartbeatRate(WorkerRow& row, const WorkerStatusMessage& s, double time, double window_s) {
  auto& beats = row.beats;
  if (!beats.empty() &&
      (row.status.incarnation != s.incarnation || s.env_steps < beats.back().second ||
       time < beats.back().first)) {
    beats.clear();
  }
  beats.emplace_back(time, s.env_steps);
  while (beats.size() > 2 && time - beats[1].first >= window_s) beats.pop_front();
  const double span = beats.back().first - beats.front().first;
  if (beats.size() < 2 || span <= 0) return s.env_steps_per_s;  // one heartbeat: its own figure
  return static_cast<double>(beats.back().second - beats.front().second) / span;
}

}  // namespace

std::vector<PointUpdate> RunModel::OnWorkerStatus(const WorkerStatusMessage& s, double now) {
  std::vector<PointUpdate> out;
  auto& row = workers_[s.worker_id];
  row.worker_id = s.worker_id;
  // The worker's own clock when it sends one (a replay has no dashboard clock of its time).
  row.env_steps_per_s = HeartbeatRate(row, s, s.wall_time > 0 ? s.wall_time : now,
                                      options_.rate_window_s);
  row.status = s;
  row.last_seen = now;
  row.lost = false;
  row.policy_lag = learner_version_ > s.policy_version ? learner_version_ - s.policy_version : 0;
  double total_steps = 0, total_rate = 0;
  for (const auto& [id, w] : workers_) {
    total_steps += static_cast<double>(w.status.env_steps);
    if (!w.lost) total_rate += w.env_steps_per_s;
  }
  env_steps_ = std::max(env_steps_, total_steps);
  const int64_t w = s.worker_id;
  const double x = total_steps;
  Append({"env_steps_per_s", w}, {x, s.wall_time, row.env_steps_per_s}, &out);
  Append({"policy_lag", w}, {x, s.wall_time, static_cast<double>(row.policy_lag)}, &out);
  // The run's total rate is the learner's "env_steps_per_s" (what it received); a sum of the
  // heartbeats is kept for the summary only.
  total_env_steps_per_s_ = total_rate;
  return out;
}

void RunModel::SetWorld(World world) { world_ = std::move(world); }

void RunModel::SetTestTiers(const json& tiers) { test_tiers_ = CompactTestTiers(tiers); }

json CompactTestTiers(const json& tiers) {
  json out = json::array();
  if (!tiers.is_array()) return out;
  for (const json& t : tiers) {
    if (!t.is_object() || !t.contains("tier") || !t["tier"].is_string()) continue;
    const auto rate = t.find("success_rate");
    json c = {{"tier", t["tier"]},
              {"description", t.value("description", "")},
              {"episodes", t.value("episodes", 0)},
              {"success_rate", rate != t.end() && rate->is_number() ? *rate : json(nullptr)},
              {"ci95", t.contains("ci95") && t["ci95"].is_array() ? t["ci95"] : json(nullptr)},
              {"baselines", json::object()}};
    if (const auto b = t.find("baselines"); b != t.end() && b->is_object()) {
      for (auto it = b->begin(); it != b->end(); ++it) {
        if (it->is_number()) c["baselines"][it.key()] = *it;
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

void RunModel::Heard(uint32_t worker_id, double now) {
  const auto it = workers_.find(worker_id);
  if (it == workers_.end() || it->second.last_seen == 0) return;
  it->second.last_seen = std::max(it->second.last_seen, now);
}

bool RunModel::UpdateLiveness(double now) {
  if (!live_) return false;
  bool changed = false;
  for (auto& [id, row] : workers_) {
    if (row.last_seen == 0 && row.status.pid == 0) continue;  // known only from episodes/metrics
    const bool lost = now - row.last_seen > options_.lost_after_s;
    if (lost != row.lost) {
      changed = true;
      if (lost) ++row.times_lost;
      row.lost = lost;
    }
  }
  return changed;
}

double RunModel::return_mean() const {
  return window_.empty() ? 0.0 : window_sum_ / static_cast<double>(window_.size());
}

double RunModel::return_std() const {
  if (window_.size() < 2) return 0.0;
  const double n = static_cast<double>(window_.size());
  const double mean = window_sum_ / n;
  const double var = std::max(0.0, window_sum_sq_ / n - mean * mean);
  return std::sqrt(var);
}

double RunModel::rate(const std::string& outcome_class) const {
  if (window_.empty()) return 0.0;
  const auto it = window_counts_.find(outcome_class);
  const size_t count = it == window_counts_.end() ? 0 : it->second;
  return static_cast<double>(count) / static_cast<double>(window_.size());
}

std::map<std::string, double> RunModel::Latest() const {
  std::map<std::string, double> out;
  for (const auto& [key, points] : series_) {
    if (key.worker == kNoWorker && !points.empty()) out[key.name] = points.back().value;
  }
  return out;
}

json RunModel::WorkersJson(double now) const {
  json rows = json::array();
  for (const auto& [id, row] : workers_) {
    const bool heard = row.last_seen != 0 || row.status.pid != 0;
    json r = {{"worker", id},
              {"state", !live_ ? "ended" : !heard ? "unknown" : row.lost ? "lost" : "alive"},
              {"heartbeat_age_s", heard && live_ ? json(now - row.last_seen) : json(nullptr)},
              {"times_lost", row.times_lost},
              {"pid", row.status.pid},
              {"incarnation", row.status.incarnation},
              {"env_steps", row.status.env_steps},
              {"episodes", row.status.episodes},
              {"env_steps_per_s", row.env_steps_per_s},
              {"policy_version", row.status.policy_version},
              {"policy_lag", row.policy_lag},
              {"samples_sent", row.status.samples_sent},
              {"publish_failures", row.status.publish_failures},
              {"weights_rejected", row.status.weights_rejected},
              {"samples_lost", row.samples_lost ? json(*row.samples_lost) : json(nullptr)},
              {"samples_rejected", row.samples_rejected ? json(*row.samples_rejected) : json(nullptr)}};
    rows.push_back(std::move(r));
  }
  return rows;
}

json RunModel::RecentJson() const {
  json out = json::array();
  for (const auto& rec : recent_) {
    const auto& e = rec.episode;
    out.push_back({{"worker", e.worker_id},
                   {"outcome", e.outcome},
                   {"class", OutcomeClass(e.outcome)},
                   {"return", e.episode_return},
                   {"length", e.length},
                   {"scenario", e.scenario},
                   {"policy_version", e.policy_version},
                   {"wall_time", rec.wall_time},
                   {"path", PathJson(e.path)},
                   {"planned_path", PathJson(e.planned_path)},
                   {"master_path", PathJson(e.master_path)}});
  }
  return out;
}

json RunModel::Snapshot(double now) const {
  json series = json::array();
  for (const auto& [key, points] : series_) {
    json x = json::array(), t = json::array(), v = json::array();
    for (const auto& p : points) {
      x.push_back(p.env_steps);
      t.push_back(p.wall_time);
      v.push_back(p.value);
    }
    series.push_back({{"name", key.name}, {"worker", key.worker}, {"x", x}, {"t", t}, {"v", v}});
  }
  return {{"id", run_id_},
          {"live", live_},
          {"episodes", episodes_},
          {"env_steps", env_steps_},
          {"learner_version", learner_version_},
          {"outcomes", outcome_counts_},
          {"series", std::move(series)},
          {"workers", WorkersJson(now)},
          {"recent", RecentJson()},
          {"test_tiers", test_tiers_},
          {"world", world_ ? ToJson(*world_) : json(nullptr)}};
}

json ToJson(const World& w) {
  json boxes = json::array();
  for (const auto& b : w.buildings) boxes.push_back({b.x0, b.y0, b.z0, b.x1, b.y1, b.z1});
  json masters = json::array();
  for (const auto& p : w.master_paths) masters.push_back(PathJson(p));
  return {{"nx", w.nx},           {"ny", w.ny},         {"nz", w.nz},
          {"cell_size", w.cell_size}, {"buildings", boxes}, {"master_paths", masters},
          {"planned_path", PathJson(w.planned_path)}};
}

World WorldFromJson(const json& j) {
  World w;
  try {
    w.nx = j.at("nx").get<int>();
    w.ny = j.at("ny").get<int>();
    w.nz = j.at("nz").get<int>();
    w.cell_size = j.value("cell_size", 1.0);
    for (const auto& b : j.at("buildings")) {
      if (!b.is_array() || b.size() != 6) {
        throw std::invalid_argument("a building must be [x0, y0, z0, x1, y1, z1], got " + b.dump());
      }
      w.buildings.push_back({b[0].get<double>(), b[1].get<double>(), b[2].get<double>(),
                             b[3].get<double>(), b[4].get<double>(), b[5].get<double>()});
    }
    for (const auto& p : j.value("master_paths", json::array())) {
      w.master_paths.push_back(p.get<std::vector<float>>());
    }
    w.planned_path = j.value("planned_path", std::vector<float>{});
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("world: ") + e.what());
  }
  if (w.nx <= 0 || w.ny <= 0 || w.nz <= 0) {
    throw std::invalid_argument("world: map size must be positive, got " + std::to_string(w.nx) +
                                "x" + std::to_string(w.ny) + "x" + std::to_string(w.nz));
  }
  return w;
}

}  // namespace wingman::dashboard
