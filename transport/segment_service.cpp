#include "transport/segment_service.h"

#include <algorithm>
#include <chrono>

#include "transport/learner_run.h"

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

SegmentServiceResult RunSegmentLearnerService(
    const LearnerServiceOptions& o, SegmentTrainer* trainer, LearnerTransport& transport,
    const Evaluator& evaluate, const std::function<void(const nlohmann::json&)>& on_record,
    const std::atomic<bool>& stop) {
  if (!trainer) throw std::invalid_argument("RunSegmentLearnerService: no trainer");
  LearnerInbox& inbox = transport.inbox();
  SegmentServiceResult sr;
  LearnerServiceResult& r = sr.service;
  LearnerRun run(o, transport, evaluate, on_record, &r);
  double lag_sum = 0;
  auto publish_weights = [&] {
    run.PublishWeights(trainer->version(), trainer->Architecture(), trainer->Params());
  };
  auto family_metrics = [&] {
    sr.mean_lag = sr.segments ? lag_sum / static_cast<double>(sr.segments) : 0.0;
    FamilyMetrics f;
    f.train = trainer->TakeMetrics();
    f.record = {{"segments", sr.ToJson()}};
    f.values = {{"stale_segments", static_cast<double>(sr.stale)}, {"mean_lag", sr.mean_lag}};
    return f;
  };
  auto params = [&] { return trainer->Params(); };

  publish_weights();  // the first version: late joiners get it (TRANSIENT_LOCAL)
  std::vector<RolloutSegment> segments;
  std::vector<EpisodeSummaryMessage> episodes;
  while (true) {
    r.stop_reason = run.StopReason(stop);
    if (!r.stop_reason.empty()) break;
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
        if (o.state_every && r.updates % o.state_every == 0) run.SaveState();
      }
    }
    episodes.clear();
    inbox.DrainEpisodes(&episodes);
    run.AddEpisodes(episodes);
    if (run.Periodic(true, family_metrics, params)) {
      r.stop_reason = "target";
      break;
    }
  }
  run.Metrics(run.Elapsed(), family_metrics());
  publish_weights();
  if (!o.checkpoint_dir.empty()) trainer->Checkpoint(o.checkpoint_dir, r.updates);
  run.SaveState();
  if (evaluate) r.final_eval = run.Evaluate("final", trainer->Params());
  r.wall_s = run.Elapsed();
  return sr;
}

}  // namespace wingman::transport
