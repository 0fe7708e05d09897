#include "dashboard/hub.h"

#include "dashboard/prometheus.h"

namespace wingman::dashboard {

using nlohmann::json;

double Hub::SteadySeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

double Hub::WallSeconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Hub::Hub(ModelOptions options, Clock clock, Clock wall_clock, size_t max_events)
    : options_(options),
      clock_(std::move(clock)),
      wall_clock_(std::move(wall_clock)),
      max_events_(std::max<size_t>(max_events, 1)) {}

RunModel& Hub::Run(const std::string& id) {
  auto it = runs_.find(id);
  if (it == runs_.end()) {
    it = runs_.emplace(id, RunModel(id, options_)).first;
    Publish("run", json{{"run", id}}.dump());
  }
  return it->second;
}

void Hub::Publish(std::string type, std::string data) {
  events_.push_back({next_id_++, std::move(type), std::move(data), {}, {}});
  while (events_.size() > max_events_) events_.pop_front();
  cv_.notify_all();
}

void Hub::PublishPoints(const std::string& run, const std::vector<PointUpdate>& points) {
  if (points.empty()) return;
  json p = json::array();
  for (const auto& u : points) {
    p.push_back({u.key.name, u.key.worker, u.point.env_steps, u.point.wall_time, u.point.value});
  }
  std::string elements = p.dump();
  elements = elements.substr(1, elements.size() - 2);  // [a,b] -> a,b
  Publish("points", json{{"run", run}, {"p", std::move(p)}}.dump());
  events_.back().run = run;
  events_.back().points = std::move(elements);
}

namespace {
enum Kind { kLearnerKind, kEpisodeKind, kStatusKind };
}  // namespace

bool Hub::Accept(const std::string& run, int kind, Source source) {
  if (kind == kLearnerKind && source == Source::kLive && folder_runs_.count(run)) {
    ++dropped_;
    return false;
  }
  const Source owner = owner_.try_emplace({run, kind}, source).first->second;
  if (owner != source) ++dropped_;
  return owner == source;
}

void Hub::AddFolderRun(const std::string& run_id) {
  std::lock_guard lock(mutex_);
  folder_runs_[run_id] = true;
}

uint64_t Hub::dropped_duplicates() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

void Hub::OnLearnerMetrics(const LearnerMetricsMessage& m, Source source) {
  // The learner stamps its metrics with seconds since its start; anchor them to the wall clock
  // when first heard of so that they share the time axis with the episodes and heartbeats.
  constexpr double kEpochLike = 1e8;  // about 1973: anything smaller is a relative time
  const double wall = wall_clock_();
  std::lock_guard lock(mutex_);
  if (!Accept(m.run_id, kLearnerKind, source)) return;
  if (m.wall_time < kEpochLike) {
    const double anchor = start_anchor_.try_emplace(m.run_id, wall - m.wall_time).first->second;
    LearnerMetricsMessage shifted = m;
    shifted.wall_time += anchor;
    PublishPoints(m.run_id, Run(m.run_id).OnLearnerMetrics(shifted));
    return;
  }
  PublishPoints(m.run_id, Run(m.run_id).OnLearnerMetrics(m));
}

void Hub::OnEpisode(const EpisodeSummaryMessage& e, std::optional<double> wall, Source source) {
  const double t = wall ? *wall : wall_clock_();
  std::lock_guard lock(mutex_);
  if (!Accept(e.run_id, kEpisodeKind, source)) return;
  PublishPoints(e.run_id, Run(e.run_id).OnEpisode(e, t));
  // Episodes arrive as long as the worker's transitions do: a busy worker whose heartbeat is late
  // is not lost.
  if (source == Source::kLive) Run(e.run_id).Heard(e.worker_id, clock_());
}

void Hub::OnWorkerStatus(const WorkerStatusMessage& s, Source source) {
  const double now = clock_();
  std::lock_guard lock(mutex_);
  if (!Accept(s.run_id, kStatusKind, source)) return;
  PublishPoints(s.run_id, Run(s.run_id).OnWorkerStatus(s, now));
}

void Hub::SetWorld(const std::string& run_id, World world) {
  std::lock_guard lock(mutex_);
  json j = ToJson(world);
  Run(run_id).SetWorld(std::move(world));
  Publish("world", json{{"run", run_id}, {"world", std::move(j)}}.dump());
}

void Hub::SetLive(const std::string& run_id, bool live) {
  std::lock_guard lock(mutex_);
  RunModel& run = Run(run_id);
  if (run.live() == live) return;
  run.set_live(live);
  Publish("run", json{{"run", run_id}, {"live", live}}.dump());
}

void Hub::SetTestTiers(const std::string& run_id, const json& tiers) {
  std::lock_guard lock(mutex_);
  RunModel& run = Run(run_id);
  const json before = run.test_tiers();
  run.SetTestTiers(tiers);
  if (run.test_tiers() == before) return;
  Publish("tiers", json{{"run", run_id}, {"tiers", run.test_tiers()}}.dump());
}

std::vector<HubEvent> Hub::WaitEvents(uint64_t after, std::chrono::milliseconds timeout,
                                      bool* stale) {
  std::unique_lock lock(mutex_);
  *stale = false;
  cv_.wait_for(lock, timeout, [&] { return stopped_ || next_id_ - 1 > after; });
  std::vector<HubEvent> out;
  if (events_.empty() || next_id_ - 1 <= after) return out;
  if (events_.front().id > after + 1) {
    *stale = true;
    return out;
  }
  for (auto it = events_.begin() + static_cast<std::ptrdiff_t>(after + 1 - events_.front().id);
       it != events_.end(); ++it) {
    out.push_back(*it);
  }
  return out;
}

uint64_t Hub::last_event_id() const {
  std::lock_guard lock(mutex_);
  return next_id_ - 1;
}

json Hub::Snapshot(uint64_t* last_event) const {
  const double now = clock_();
  std::lock_guard lock(mutex_);
  json runs = json::array();
  for (const auto& [id, run] : runs_) runs.push_back(run.Snapshot(now));
  if (last_event) *last_event = next_id_ - 1;
  return {{"runs", std::move(runs)}, {"lost_after_s", options_.lost_after_s}};
}

json Hub::Tick(std::map<std::string, uint64_t>* sent) {
  const double now = clock_();
  std::lock_guard lock(mutex_);
  json out = json::object();
  for (auto& [id, run] : runs_) {
    run.UpdateLiveness(now);
    json r = {{"workers", run.WorkersJson(now)},
              {"episodes", run.episodes()},
              {"env_steps", run.env_steps()},
              {"outcomes", run.outcome_counts()}};
    auto& version = (*sent)[id];
    if (run.recent_version() != version) {
      r["recent"] = run.RecentJson();
      version = run.recent_version();
    }
    out[id] = std::move(r);
  }
  return out;
}

std::string Hub::Prometheus() {
  const double now = clock_();
  std::lock_guard lock(mutex_);
  for (auto& [id, run] : runs_) run.UpdateLiveness(now);
  return RenderRuns(runs_, now);
}

std::vector<std::string> Hub::RunIds() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> ids;
  for (const auto& [id, run] : runs_) ids.push_back(id);
  return ids;
}

void Hub::Stop() {
  std::lock_guard lock(mutex_);
  stopped_ = true;
  cv_.notify_all();
}

bool Hub::stopped() const {
  std::lock_guard lock(mutex_);
  return stopped_;
}

}  // namespace wingman::dashboard
