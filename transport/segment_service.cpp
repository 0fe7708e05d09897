#include "transport/segment_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <sstream>

namespace wingman::transport {

const char* ToString(SegmentUse use) {
  switch (use) {
    case SegmentUse::kApplied:
      return "applied";
    case SegmentUse::kQueued:
      return "queued";
    case SegmentUse::kStale:
      return "stale";
    case SegmentUse::kRejected:
      return "rejected";
  }
  return "unknown";
}

nlohmann::json SegmentServiceResult::ToJson() const {
  return {{"segments", segments}, {"applied", applied}, {"queued", queued},  {"stale", stale},
          {"rejected", rejected}, {"mean_lag", mean_lag}, {"max_lag", max_lag}};
}

namespace {

using Clock = std::chrono::steady_clock;

std::string ThresholdKey(double t) {
  std::ostringstream os;
  os << t;
  return os.str();
}

}  // namespace

SegmentServiceResult RunSegmentLearnerService(
    const LearnerServiceOptions& o, SegmentTrainer* trainer, LearnerTransport& transport,
    const Evaluator& evaluate, const std::function<void(const nlohmann::json&)>& on_record,
    const std::atomic<bool>& stop) {
  if (!trainer) throw std::invalid_argument("RunSegmentLearnerService: no trainer");
  LearnerInbox& inbox = transport.inbox();
  SegmentServiceResult sr;
  LearnerServiceResult& r = sr.service;
  for (double t : o.success_thresholds) r.time_to_success[ThresholdKey(t)] = nullptr;
  const auto start = Clock::now();
  auto elapsed = [&] {
    return o.resume.wall_s + std::chrono::duration<double>(Clock::now() - start).count();
  };
  double lag_sum = 0;
  // A resumed run continues its counters and clock (the trainer restored its version).
  r.env_steps = o.resume.env_steps;
  r.updates = o.resume.updates;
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
    w.version = r.version = trainer->version();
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

  std::deque<bool> goals;  // the last 200 training episodes: goal or not
  double last_metrics = o.resume.wall_s, last_eval = o.resume.wall_s;
  uint64_t updates_at_metrics = r.updates, steps_at_metrics = r.env_steps;
  auto emit_metrics = [&](double now) {
    const double dt = std::max(now - last_metrics, 1e-9);
    const double train_success =
        goals.empty() ? 0.0
                      : static_cast<double>(std::count(goals.begin(), goals.end(), true)) /
                            static_cast<double>(goals.size());
    sr.mean_lag = sr.segments ? lag_sum / static_cast<double>(sr.segments) : 0.0;
    nlohmann::json rec = {{"type", "learner"},
                          {"wall_s", now},
                          {"env_steps", r.env_steps},
                          {"updates", r.updates},
                          {"version", r.version},
                          {"episodes", r.episodes},
                          {"env_steps_per_s", (r.env_steps - steps_at_metrics) / dt},
                          {"updates_per_s", (r.updates - updates_at_metrics) / dt},
                          {"train_success_rate", train_success},
                          {"segments", sr.ToJson()},
                          {"inbox", InboxJson(inbox)}};
    LearnerMetricsMessage m;
    m.run_id = o.run_id;
    m.version = r.version;
    m.updates = r.updates;
    m.env_steps = r.env_steps;
    m.wall_time = now;
    for (auto& [name, value] : trainer->TakeMetrics()) {
      rec["train"][name] = value;
      m.names.push_back(name);
      m.values.push_back(value);
    }
    m.names.insert(m.names.end(),
                   {"env_steps_per_s", "updates_per_s", "train_success_rate", "workers_alive",
                    "workers_stalled", "lost_batches", "rejected", "stale_segments", "mean_lag"});
    m.values.insert(
        m.values.end(),
        {rec["env_steps_per_s"].get<double>(), rec["updates_per_s"].get<double>(), train_success,
         rec["inbox"]["workers_alive"].get<double>(), rec["inbox"]["workers_stalled"].get<double>(),
         rec["inbox"]["lost_batches"].get<double>(), rec["inbox"]["rejected_total"].get<double>(),
         static_cast<double>(sr.stale), sr.mean_lag});
    transport.PublishMetrics(m);
    if (on_record) on_record(rec);
    last_metrics = now;
    updates_at_metrics = r.updates;
    steps_at_metrics = r.env_steps;
  };

  publish_weights();  // the first version: late joiners get it (TRANSIENT_LOCAL)
  std::vector<RolloutSegment> segments;
  std::vector<EpisodeSummaryMessage> episodes;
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
    segments.clear();
    inbox.DrainSegments(&segments, 16, std::chrono::milliseconds(5));
    for (const RolloutSegment& seg : segments) {
      const uint64_t version = trainer->version();
      const uint64_t lag = version > seg.policy_version ? version - seg.policy_version : 0;
      ++sr.segments;
      lag_sum += static_cast<double>(lag);
      sr.max_lag = std::max(sr.max_lag, lag);
      r.env_steps += static_cast<uint64_t>(seg.steps) * seg.envs;
      if (o.max_env_steps) {
        trainer->SetProgress(std::min(1.0, static_cast<double>(r.env_steps) / o.max_env_steps));
      }
      switch (trainer->Consume(seg)) {
        case SegmentUse::kApplied:
          ++sr.applied;
          ++r.updates;
          break;
        case SegmentUse::kQueued:
          ++sr.queued;
          break;
        case SegmentUse::kStale:
          ++sr.stale;
          break;
        case SegmentUse::kRejected:
          ++sr.rejected;
          break;
      }
      if (trainer->BatchReady()) {
        trainer->UpdateBatch();
        ++r.updates;
      }
      if (trainer->version() != version) {
        publish_weights();
        if (o.checkpoint_every && !o.checkpoint_dir.empty() &&
            r.updates % o.checkpoint_every == 0) {
          trainer->Checkpoint(o.checkpoint_dir, r.updates);
        }
        if (o.state_every && r.updates % o.state_every == 0) save_state();
      }
    }
    episodes.clear();
    inbox.DrainEpisodes(&episodes);
    for (const auto& e : episodes) {
      goals.push_back(e.outcome == "goal");
      if (goals.size() > 200) goals.pop_front();
    }
    r.episodes += episodes.size();

    const double now = elapsed();
    if (now - last_metrics >= o.metrics_period_s) emit_metrics(now);
    if (o.state_every_s > 0 && r.updates > o.resume.updates && now - last_state >= o.state_every_s)
      save_state();
    if (evaluate && o.eval_period_s > 0 && now - last_eval >= o.eval_period_s && r.updates > 0) {
      const nlohmann::json e = evaluate_now("periodic");
      last_eval = elapsed();
      if (o.target_success > 0 && e.value("success_rate", 0.0) >= o.target_success) {
        r.stop_reason = "target";
        break;
      }
    }
  }
  emit_metrics(elapsed());
  publish_weights();
  if (!o.checkpoint_dir.empty()) trainer->Checkpoint(o.checkpoint_dir, r.updates);
  save_state();
  if (evaluate) r.final_eval = evaluate_now("final");
  r.wall_s = elapsed();
  return sr;
}

}  // namespace wingman::transport
