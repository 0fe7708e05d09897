#include "transport/learner_run.h"

#include "common/run_record.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <sstream>

namespace wingman::transport {

namespace {

constexpr size_t kSuccessWindow = 200;

std::string ThresholdKey(double t) {
  std::ostringstream os;
  os << t;
  return os.str();
}

}  // namespace

LearnerRun::LearnerRun(const LearnerServiceOptions& o, LearnerTransport& transport,
                       const Evaluator& evaluate,
                       const std::function<void(const nlohmann::json&)>& on_record,
                       LearnerServiceResult* result)
    : o_(o), transport_(transport), evaluate_(evaluate), on_record_(on_record), r_(*result),
      last_state_(o.resume.wall_s), last_metrics_(o.resume.wall_s), last_eval_(o.resume.wall_s),
      updates_at_metrics_(o.resume.updates), steps_at_metrics_(o.resume.env_steps) {
  for (double t : o.success_thresholds) r_.time_to_success[ThresholdKey(t)] = nullptr;
  r_.env_steps = o.resume.env_steps;
  r_.updates = o.resume.updates;
  r_.version = o.resume.version;
  r_.episodes = o.resume.episodes;
}

double LearnerRun::Elapsed() const {
  return o_.resume.wall_s + std::chrono::duration<double>(Clock::now() - start_).count();
}

std::string LearnerRun::StopReason(const std::atomic<bool>& stop) const {
  if (stop.load(std::memory_order_relaxed)) return "stopped";
  if (o_.max_env_steps && r_.env_steps >= o_.max_env_steps) return "budget";
  if (o_.max_seconds > 0 && Elapsed() >= o_.max_seconds) return "time";
  return "";
}

void LearnerRun::PublishWeights(uint64_t version, const std::string& architecture,
                                std::vector<float> params) {
  WeightsMessage w;
  w.run_id = o_.run_id;
  w.version = r_.version = version;
  w.architecture = architecture;
  w.params = std::move(params);
  if (!transport_.PublishWeights(w)) {
    spdlog::warn("learner: weights version {} not published", w.version);
  }
  transport_.inbox().SetLearnerVersion(r_.version);
}

void LearnerRun::AddEpisodes(const std::vector<EpisodeSummaryMessage>& episodes) {
  for (const auto& e : episodes) {
    goals_.push_back(e.outcome == "goal");
    if (goals_.size() > kSuccessWindow) goals_.pop_front();
  }
  r_.episodes += episodes.size();
}

double LearnerRun::TrainSuccess() const {
  if (goals_.empty()) return 0.0;
  return static_cast<double>(std::count(goals_.begin(), goals_.end(), true)) /
         static_cast<double>(goals_.size());
}

void LearnerRun::SaveState() {
  if (!o_.save_state) return;
  last_state_ = Elapsed();
  o_.save_state({r_.env_steps, r_.updates, r_.version, r_.episodes, last_state_});
}

bool LearnerRun::Periodic(bool training, const std::function<FamilyMetrics()>& metrics,
                          const std::function<std::vector<float>()>& params) {
  const double now = Elapsed();
  if (now - last_metrics_ >= o_.metrics_period_s) Metrics(now, metrics());
  if (training && o_.state_every_s > 0 && r_.updates > o_.resume.updates &&
      now - last_state_ >= o_.state_every_s) {
    SaveState();
  }
  if (training && evaluate_ && o_.eval_period_s > 0 && now - last_eval_ >= o_.eval_period_s &&
      r_.updates > 0) {
    const nlohmann::json e = Evaluate("periodic", params());
    last_eval_ = Elapsed();
    return o_.target_success > 0 && e.value("success_rate", 0.0) >= o_.target_success;
  }
  return false;
}

void LearnerRun::Metrics(double now, const FamilyMetrics& family) {
  const double dt = std::max(now - last_metrics_, 1e-9);
  const double train_success = TrainSuccess();
  nlohmann::json rec = LearnerRecord(
      {now, static_cast<int64_t>(r_.env_steps), static_cast<int64_t>(r_.updates),
       static_cast<int64_t>(r_.episodes), (r_.env_steps - steps_at_metrics_) / dt,
       (r_.updates - updates_at_metrics_) / dt, train_success},
      family.train);
  rec["version"] = r_.version;
  rec.update(family.record);
  rec["inbox"] = InboxJson(transport_.inbox());
  LearnerMetricsMessage m;
  m.run_id = o_.run_id;
  m.version = r_.version;
  m.updates = r_.updates;
  m.env_steps = r_.env_steps;
  m.wall_time = now;
  for (const auto& [name, value] : family.train) {
    m.names.push_back(name);
    m.values.push_back(value);
  }
  const nlohmann::json& inbox = rec["inbox"];
  const std::vector<std::pair<std::string, double>> common = {
      {"env_steps_per_s", rec["env_steps_per_s"].get<double>()},
      {"updates_per_s", rec["updates_per_s"].get<double>()},
      {"train_success_rate", train_success},
      {"workers_alive", inbox["workers_alive"].get<double>()},
      {"workers_stalled", inbox["workers_stalled"].get<double>()},
      {"lost_batches", inbox["lost_batches"].get<double>()},
      {"rejected", inbox["rejected_total"].get<double>()}};
  for (const auto* list : {&common, &family.values}) {
    for (const auto& [name, value] : *list) {
      m.names.push_back(name);
      m.values.push_back(value);
    }
  }
  transport_.PublishMetrics(m);
  if (on_record_) on_record_(rec);
  last_metrics_ = now;
  updates_at_metrics_ = r_.updates;
  steps_at_metrics_ = r_.env_steps;
}

nlohmann::json LearnerRun::Evaluate(const char* kind, const std::vector<float>& params) {
  nlohmann::json e = evaluate_(params);
  const double t = Elapsed();
  const double rate = e.value("success_rate", 0.0);
  for (double th : o_.success_thresholds) {
    auto& slot = r_.time_to_success[ThresholdKey(th)];
    if (slot.is_null() && rate >= th) slot = t;
  }
  nlohmann::json rec = EvalRecord(kind, t, static_cast<int64_t>(r_.env_steps),
                                  static_cast<int64_t>(r_.updates), e);
  rec["version"] = r_.version;
  r_.evaluations.push_back(rec);
  if (on_record_) on_record_(rec);
  return e;
}

}  // namespace wingman::transport
