#include "transport/learner_service.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "transport/learner_run.h"

namespace wingman::transport {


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
  LearnerRun run(o, transport, evaluate, on_record, &r);
  auto publish_weights = [&] {
    run.PublishWeights(r.version + 1, trainer->Architecture(), trainer->Params());
  };
  auto family_metrics = [&] {
    FamilyMetrics f;
    if (o.train) f.train = trainer->TakeMetrics();
    return f;
  };
  auto params = [&] { return trainer->Params(); };

  if (o.train) publish_weights();  // version 1: late joiners get it (TRANSIENT_LOCAL)
  std::vector<TransitionBatch> batches;
  std::vector<EpisodeSummaryMessage> episodes;
  while (true) {
    r.stop_reason = run.StopReason(stop);
    if (!r.stop_reason.empty()) break;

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
    run.AddEpisodes(episodes);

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
        if (o.state_every && r.updates % o.state_every == 0) run.SaveState();
      }
    }

    if (run.Periodic(o.train, family_metrics, params)) {
      r.stop_reason = "target";
      break;
    }
  }
  run.Metrics(run.Elapsed(), family_metrics());
  if (o.train) {
    publish_weights();
    if (!o.checkpoint_dir.empty()) trainer->Checkpoint(o.checkpoint_dir, r.updates);
    run.SaveState();
    if (evaluate) r.final_eval = run.Evaluate("final", trainer->Params());
  }
  r.wall_s = run.Elapsed();
  return r;
}

}  // namespace wingman::transport
