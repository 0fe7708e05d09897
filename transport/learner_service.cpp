#include "transport/learner_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <sstream>

namespace wingman::transport {

namespace {

using Clock = std::chrono::steady_clock;

std::string ThresholdKey(double t) {
  std::ostringstream os;
  os << t;
  return os.str();
}

// Success rate of the last `window` training episodes (exploring policy; the held-out evaluation
// is the real measure).
class EpisodeWindow {
 public:
  void Add(const EpisodeSummaryMessage& e) {
    goals_.push_back(e.outcome == "goal");
    if (goals_.size() > kWindow) goals_.pop_front();
  }
  double rate() const {
    if (goals_.empty()) return 0;
    return static_cast<double>(std::count(goals_.begin(), goals_.end(), true)) / goals_.size();
  }

 private:
  static constexpr size_t kWindow = 200;
  std::deque<bool> goals_;
};

}  // namespace

nlohmann::json InboxJson(LearnerInbox& inbox) {
  const InboxStats s = inbox.Stats();
  nlohmann::json rejected = nlohmann::json::object();
  for (size_t r = 0; r < s.rejected.size(); ++r) {
    rejected[ToString(static_cast<RejectReason>(r))] = s.rejected[r];
  }
  nlohmann::json workers = nlohmann::json::array();
  size_t alive = 0, stalled = 0;
  uint64_t times_stalled = 0;
  const double now = inbox.Now();
  for (const WorkerRecord& w : inbox.Workers()) {
    alive += w.state == WorkerState::kAlive;
    stalled += w.state == WorkerState::kStalled;
    times_stalled += w.times_stalled;
    workers.push_back({{"id", w.worker_id},
                       {"state", ToString(w.state)},
                       {"pid", w.pid},
                       {"transitions", w.transitions},
                       {"batches", w.batches},
                       {"lost_batches", w.lost_batches},
                       {"rejected", w.rejected},
                       {"impersonations", w.impersonations},
                       {"restarts", w.restarts},
                       {"times_lost", w.times_lost},
                       {"times_back", w.times_back},
                       {"times_stalled", w.times_stalled},
                       {"data_age_s", now - w.last_data_s},
                       {"policy_lag", w.policy_lag},
                       {"max_policy_lag", w.max_policy_lag},
                       {"env_steps", w.status.env_steps},
                       {"env_steps_per_s", w.status.env_steps_per_s},
                       {"heartbeat_age_s", now - w.status_s},  // env_steps is this old
                       {"publish_failures", w.status.publish_failures}});
  }
  return {{"batches", s.batches},
          {"transitions", s.transitions},
          {"segments", s.segments},
          {"foreign_run", s.foreign_run},
          {"rejected", rejected},
          {"rejected_total", s.rejected_total},
          {"lost_batches", s.lost_batches},
          {"impersonation", s.impersonation},
          {"episodes", s.episodes},
          {"queue_waits", s.queue_waits},
          {"episodes_overflow", s.episodes_overflow},
          {"queued", inbox.queued_batches()},
          {"workers_alive", alive},
          {"workers_stalled", stalled},
          {"times_stalled", times_stalled},
          {"workers", workers}};
}

LearnerServiceResult RunLearnerService(const LearnerServiceOptions& o, Trainer* trainer,
                                       LearnerTransport& transport, const Evaluator& evaluate,
                                       const std::function<void(const nlohmann::json&)>& on_record,
                                       const std::atomic<bool>& stop) {
  if (o.train && !trainer)
    throw std::invalid_argument("RunLearnerService: training needs a trainer");
  LearnerInbox& inbox = transport.inbox();
  LearnerServiceResult r;
  for (double t : o.success_thresholds) r.time_to_success[ThresholdKey(t)] = nullptr;
  const auto start = Clock::now();
  auto elapsed = [&] {
    return o.resume.wall_s + std::chrono::duration<double>(Clock::now() - start).count();
  };
  r.env_steps = o.resume.env_steps;
  r.updates = o.resume.updates;
  r.version = o.resume.version;
  r.episodes = o.resume.episodes;
  double last_state = o.resume.wall_s;
  auto save_state = [&] {
    if (!o.save_state) return;
    last_state = elapsed();
    o.save_state({r.env_steps, r.updates, r.version, r.episodes, last_state});
  };

  auto publish_weights = [&] {
    WeightsMessage w;
    w.run_id = o.run_id;
    w.version = ++r.version;
    w.architecture = trainer->Architecture();
    w.params = trainer->Params();
    if (!transport.PublishWeights(w))
      spdlog::warn("learner: weights version {} not published", w.version);
    inbox.SetLearnerVersion(r.version);
  };
  auto evaluate_now = [&](const char* kind) {
    nlohmann::json e = evaluate(trainer->Params());
    const double t = elapsed();
    const double rate = e.value("success_rate", 0.0);
    for (double th : o.success_thresholds) {
      auto& slot = r.time_to_success[ThresholdKey(th)];
      if (slot.is_null() && rate >= th) slot = t;
    }
    nlohmann::json rec = {
        {"type", "eval"},       {"kind", kind},         {"wall_s", t}, {"env_steps", r.env_steps},
        {"updates", r.updates}, {"version", r.version}, {"eval", e}};
    r.evaluations.push_back(rec);
    if (on_record) on_record(rec);
    return e;
  };

  if (o.train) publish_weights();  // version 1: late joiners get it (TRANSIENT_LOCAL)
  EpisodeWindow window;
  std::vector<TransitionBatch> batches;
  std::vector<EpisodeSummaryMessage> episodes;
  double last_metrics = o.resume.wall_s, last_eval = o.resume.wall_s;
  uint64_t updates_at_metrics = r.updates, steps_at_metrics = r.env_steps;
  auto emit_metrics = [&](double now) {
    const double dt = std::max(now - last_metrics, 1e-9);
    nlohmann::json rec = {{"type", "learner"},
                          {"wall_s", now},
                          {"env_steps", r.env_steps},
                          {"updates", r.updates},
                          {"version", r.version},
                          {"episodes", r.episodes},
                          {"env_steps_per_s", (r.env_steps - steps_at_metrics) / dt},
                          {"updates_per_s", (r.updates - updates_at_metrics) / dt},
                          {"train_success_rate", window.rate()},
                          {"inbox", InboxJson(inbox)}};
    LearnerMetricsMessage m;
    m.run_id = o.run_id;
    m.version = r.version;
    m.updates = r.updates;
    m.env_steps = r.env_steps;
    m.wall_time = now;
    if (o.train) {
      for (auto& [name, value] : trainer->TakeMetrics()) {
        rec["train"][name] = value;
        m.names.push_back(name);
        m.values.push_back(value);
      }
    }
    m.names.insert(m.names.end(), {"env_steps_per_s", "updates_per_s", "train_success_rate",
                                   "workers_alive", "workers_stalled", "lost_batches", "rejected"});
    m.values.insert(
        m.values.end(),
        {rec["env_steps_per_s"].get<double>(), rec["updates_per_s"].get<double>(), window.rate(),
         rec["inbox"]["workers_alive"].get<double>(), rec["inbox"]["workers_stalled"].get<double>(),
         rec["inbox"]["lost_batches"].get<double>(), rec["inbox"]["rejected_total"].get<double>()});
    transport.PublishMetrics(m);
    if (on_record) on_record(rec);
    last_metrics = now;
    updates_at_metrics = r.updates;
    steps_at_metrics = r.env_steps;
  };
  while (true) {
    if (stop.load(std::memory_order_relaxed)) {
      r.stop_reason = "stopped";
      break;
    }
    if (o.max_env_steps && r.env_steps >= o.max_env_steps) {
      r.stop_reason = "budget";
      break;
    }
    if (o.max_seconds > 0 && elapsed() >= o.max_seconds) {
      r.stop_reason = "time";
      break;
    }

    // While updates are owed (replay ratio) nothing more is taken in: the bounded queues fill
    // and hold the workers back, so that learning per env step does not depend on their speed
    // and the policy lag stays small. Otherwise take a small chunk (or everything, untrained).
    const bool can_update = o.train && trainer->Ready();
    const bool owing = can_update && o.replay_ratio > 0 &&
                       r.updates < static_cast<uint64_t>(std::floor(o.replay_ratio * r.env_steps));
    batches.clear();
    if (!owing) {
      inbox.DrainTransitions(&batches, o.train ? 16 : 256,
                             std::chrono::milliseconds(can_update ? 0 : 5));
    }
    for (const TransitionBatch& b : batches) {
      if (o.train) trainer->Observe(b);
      r.env_steps += b.count;
    }
    episodes.clear();
    inbox.DrainEpisodes(&episodes);
    for (const auto& e : episodes) window.Add(e);
    r.episodes += episodes.size();

    if (o.train && trainer->Ready()) {
      // Updates owed by the replay ratio; at most 64 per pass so the inbox keeps draining.
      const uint64_t owed = o.replay_ratio > 0
                                ? static_cast<uint64_t>(std::floor(o.replay_ratio * r.env_steps))
                                : r.updates + 16;
      for (int i = 0; i < 64 && r.updates < owed; ++i) {
        trainer->Update();
        ++r.updates;
        if (r.updates % o.weights_every == 0) publish_weights();
        if (o.checkpoint_every && !o.checkpoint_dir.empty() &&
            r.updates % o.checkpoint_every == 0) {
          trainer->Checkpoint(o.checkpoint_dir, r.updates);
        }
        if (o.state_every && r.updates % o.state_every == 0) save_state();
      }
    }

    const double now = elapsed();
    if (now - last_metrics >= o.metrics_period_s) emit_metrics(now);
    if (o.train && o.state_every_s > 0 && r.updates > o.resume.updates &&
        now - last_state >= o.state_every_s) {
      save_state();
    }
    if (o.train && evaluate && o.eval_period_s > 0 && now - last_eval >= o.eval_period_s &&
        r.updates > 0) {
      const nlohmann::json e = evaluate_now("periodic");
      last_eval = elapsed();
      if (o.target_success > 0 && e.value("success_rate", 0.0) >= o.target_success) {
        r.stop_reason = "target";
        break;
      }
    }
  }
  emit_metrics(elapsed());
  if (o.train) {
    publish_weights();
    if (!o.checkpoint_dir.empty()) trainer->Checkpoint(o.checkpoint_dir, r.updates);
    save_state();
    if (evaluate) r.final_eval = evaluate_now("final");
  }
  r.wall_s = elapsed();
  return r;
}

}  // namespace wingman::transport
