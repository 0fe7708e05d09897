// The on-policy worker loop (A3C / A2C / PPO actors over any transport): whole rollout segments
// instead of transition batches, and for the synchronous algorithms a per-version quota, so that
// no environment step is spent on weights the learner will not use (PPO drops stale segments).
#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>
#include <stdexcept>
#include <thread>

#include "transport/actor_reports.h"
#include "transport/worker_loop.h"

namespace wingman::transport {

WorkerLoopStats RunSegmentWorkerLoop(const SegmentLoopOptions& o, SegmentActor& actor,
                                     WorkerTransport& transport, const std::atomic<bool>& stop) {
  if (o.rollout_steps < 1) {
    throw std::invalid_argument("RunSegmentWorkerLoop: rollout_steps must be >= 1, got " +
                                std::to_string(o.rollout_steps));
  }
  using Clock = std::chrono::steady_clock;
  WorkerLoopStats s;
  bool have_weights = false;
  uint64_t sequence = 0, sent_of_version = 0;
  WeightsMessage weights;
  RolloutSegment segment;
  std::vector<EpisodeEnd> ended;
  ActorReports reports({o.run_id, o.worker_id, o.incarnation, o.heartbeat_s, o.path_points},
                       actor.outcome_names(), transport);
  // Loads the newest weights if a newer version arrived; true when the version changed.
  auto poll_weights = [&] {
    if (!transport.PollWeights(have_weights ? s.policy_version : 0, &weights)) return false;
    std::string why;
    if (!actor.Load(weights, &why)) {
      ++s.weights_rejected;
      spdlog::warn("worker {}: rejected weights version {}: {}", o.worker_id, weights.version, why);
      return false;
    }
    have_weights = true;
    s.policy_version = weights.version;
    ++s.weights_loaded;
    sent_of_version = 0;
    return true;
  };
  // Waits (heartbeating) for a learner and for weights newer than the ones the quota is spent on.
  auto wait_until = [&](const std::function<bool()>& ready) {
    const auto t0 = Clock::now();
    while (!stop.load(std::memory_order_relaxed) && !ready()) {
      reports.StatusIfDue(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };

  reports.Status(s);
  if (!transport.LearnerConnected()) {
    ++s.learner_waits;
    wait_until([&] { return transport.LearnerConnected(); });
  }
  wait_until([&] { return poll_weights() || have_weights; });  // on-policy: never act unweighted
  while (!stop.load(std::memory_order_relaxed) &&
         (o.max_env_steps == 0 || s.env_steps < o.max_env_steps)) {
    poll_weights();
    if (o.segments_per_version > 0 && sent_of_version >= o.segments_per_version) {
      ++s.version_waits;
      s.version_wait_s += wait_until([&] { return poll_weights(); });
      continue;
    }
    ended.clear();
    actor.Collect(o.rollout_steps, &segment, &ended);
    segment.run_id = o.run_id;
    segment.worker_id = o.worker_id;
    segment.incarnation = o.incarnation;
    segment.sequence = sequence;
    s.env_steps += static_cast<uint64_t>(segment.steps) * segment.envs;
    // A write that times out (back-pressure) is retried with the same sequence number.
    while (!transport.PublishSegment(segment)) {
      ++s.publish_retries;
      if (stop.load(std::memory_order_relaxed)) {
        ++s.publish_failures;
        break;
      }
    }
    ++sequence;
    ++s.segments_sent;
    ++s.batches_sent;
    ++sent_of_version;
    for (EpisodeEnd& end : ended) reports.Episode(end, segment.policy_version, s);
    reports.StatusIfDue(s);
    if (!transport.LearnerConnected()) {
      ++s.learner_waits;
      wait_until([&] { return transport.LearnerConnected(); });
    }
  }
  reports.Status(s);
  return s;
}

}  // namespace wingman::transport
