#include "transport/learner_inbox.h"

#include <cmath>
#include <stdexcept>

namespace wingman::transport {

const char* ToString(RejectReason reason) {
  switch (reason) {
    case RejectReason::kBadShape:
      return "bad_shape";
    case RejectReason::kNonFinite:
      return "non_finite";
    case RejectReason::kBadAction:
      return "bad_action";
    case RejectReason::kBadWorker:
      return "bad_worker";
    case RejectReason::kCount:
      break;
  }
  return "unknown";
}

const char* ToString(WorkerState state) { return state == WorkerState::kAlive ? "alive" : "lost"; }

namespace {
bool AllFinite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}
}  // namespace

bool ValidateBatch(const TransitionBatch& b, const TransitionSpec& spec, RejectReason* reason) {
  const size_t n = b.count;
  const size_t obs = static_cast<size_t>(b.count) * spec.obs_dim;
  if (b.obs_dim != spec.obs_dim || n == 0 || n > spec.max_count || b.obs.size() != obs ||
      b.next_obs.size() != obs || b.actions.size() != n || b.rewards.size() != n ||
      b.terminal.size() != n || b.truncated.size() != n ||
      (!b.steps.empty() && b.steps.size() != n)) {
    *reason = RejectReason::kBadShape;
    return false;
  }
  for (uint8_t m : b.steps) {
    if (m < 1) {
      *reason = RejectReason::kBadShape;
      return false;
    }
  }
  if (!AllFinite(b.obs) || !AllFinite(b.next_obs) || !AllFinite(b.rewards)) {
    *reason = RejectReason::kNonFinite;
    return false;
  }
  for (int32_t a : b.actions) {
    if (a < 0 || static_cast<uint32_t>(a) >= spec.num_actions) {
      *reason = RejectReason::kBadAction;
      return false;
    }
  }
  return true;
}

bool ValidateSegment(const RolloutSegment& s, const TransitionSpec& spec, RejectReason* reason) {
  const size_t n = static_cast<size_t>(s.steps) * s.envs;
  const size_t obs = n * spec.obs_dim;
  if (s.obs_dim != spec.obs_dim || n == 0 || n > spec.max_segment_steps || s.obs.size() != obs ||
      s.actions.size() != n || s.rewards.size() != n || s.terminal.size() != n ||
      s.truncated.size() != n || s.behaviour_logp.size() != n || s.values.size() != n ||
      s.bootstrap_obs.size() != static_cast<size_t>(s.envs) * spec.obs_dim ||
      s.initial_state.size() % s.envs != 0) {
    *reason = RejectReason::kBadShape;
    return false;
  }
  if (!AllFinite(s.obs) || !AllFinite(s.rewards) || !AllFinite(s.behaviour_logp) ||
      !AllFinite(s.values) || !AllFinite(s.bootstrap_obs) || !AllFinite(s.initial_state)) {
    *reason = RejectReason::kNonFinite;
    return false;
  }
  for (int32_t a : s.actions) {
    if (a < 0 || static_cast<uint32_t>(a) >= spec.num_actions) {
      *reason = RejectReason::kBadAction;
      return false;
    }
  }
  return true;
}

LearnerInbox::LearnerInbox(std::string run_id, TransitionSpec spec, size_t capacity_batches,
                           double lost_after_s, uint32_t max_workers)
    : run_id_(std::move(run_id)),
      spec_(spec),
      lost_after_s_(lost_after_s),
      max_workers_(max_workers),
      queue_(capacity_batches),
      segments_(capacity_batches) {
  if (spec.obs_dim == 0 || spec.num_actions == 0) {
    throw std::invalid_argument(
        "LearnerInbox: obs_dim and num_actions must be > 0, got obs_dim = " +
        std::to_string(spec.obs_dim) + ", num_actions = " + std::to_string(spec.num_actions));
  }
}

double LearnerInbox::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

WorkerRecord& LearnerInbox::Touch(uint32_t worker_id, uint64_t incarnation) {
  const double now = Now();
  auto [it, inserted] = workers_.try_emplace(worker_id);
  WorkerRecord& w = it->second;
  if (inserted) {
    w.worker_id = worker_id;
    w.incarnation = incarnation;
  } else if (incarnation > w.incarnation) {  // the worker restarted: its sequence restarts
    w.incarnation = incarnation;
    w.next_sequence = 0;
    ++w.restarts;
  }
  // The states are updated only when asked for (Workers()): a worker silent for longer than
  // lost_after_s whose next sample arrives before anyone asked was still lost for that time, and
  // is counted so. times_lost and times_back then count every silence, however short the gap
  // between two looks at the states (a restarted worker can be back within a second).
  if (!inserted && w.state == WorkerState::kAlive && now - w.last_seen_s > lost_after_s_) {
    w.state = WorkerState::kLost;
    ++w.times_lost;
  }
  if (w.state == WorkerState::kLost) {
    w.state = WorkerState::kAlive;
    ++w.times_back;
  }
  w.last_seen_s = now;
  return w;
}

template <class Sample>
bool LearnerInbox::Account(const Sample& sample, bool valid, RejectReason reason,
                           uint64_t transitions) {
  std::lock_guard lock(mutex_);
  if (sample.run_id != run_id_) {
    ++stats_.foreign_run;
    return false;
  }
  if (sample.worker_id >= max_workers_) {
    valid = false;
    reason = RejectReason::kBadWorker;
  }
  if (!valid) {
    ++stats_.rejected[static_cast<size_t>(reason)];
    ++stats_.rejected_total;
    if (reason != RejectReason::kBadWorker) ++Touch(sample.worker_id, sample.incarnation).rejected;
    return false;
  }
  WorkerRecord& w = Touch(sample.worker_id, sample.incarnation);
  if (sample.incarnation == w.incarnation) {
    if (sample.sequence > w.next_sequence) {
      const uint64_t gap = sample.sequence - w.next_sequence;
      w.lost_batches += gap;
      stats_.lost_batches += gap;
    }
    if (sample.sequence >= w.next_sequence) w.next_sequence = sample.sequence + 1;
  }
  ++w.batches;
  w.transitions += transitions;
  w.acting_version = sample.policy_version;
  w.policy_lag =
      learner_version_ > sample.policy_version ? learner_version_ - sample.policy_version : 0;
  if (w.policy_lag > w.max_policy_lag) w.max_policy_lag = w.policy_lag;
  ++stats_.batches;
  stats_.transitions += transitions;
  return true;
}

// Outside the lock: wait for room (back-pressure), never drop a valid sample.
template <class Sample>
void LearnerInbox::PushWithBackPressure(BoundedQueue<Sample>& queue, Sample&& sample) {
  using namespace std::chrono_literals;
  bool waited = false;
  while (!queue.Push(std::move(sample), 100ms)) {
    if (queue.closed()) return;
    waited = true;
  }
  if (waited) CountQueueWait();
}

void LearnerInbox::CountQueueWait() {
  std::lock_guard lock(mutex_);
  ++stats_.queue_waits;
}

bool LearnerInbox::WaitForTransitionRoom(std::chrono::milliseconds timeout) {
  CountQueueWait();
  return queue_.WaitForRoom(timeout);
}

bool LearnerInbox::WaitForSegmentRoom(std::chrono::milliseconds timeout) {
  CountQueueWait();
  return segments_.WaitForRoom(timeout);
}

void LearnerInbox::OnTransitions(TransitionBatch&& batch) {
  RejectReason reason{};
  const bool valid = ValidateBatch(batch, spec_, &reason);
  if (!Account(batch, valid, reason, batch.count)) return;
  PushWithBackPressure(queue_, std::move(batch));
}

void LearnerInbox::OnSegment(RolloutSegment&& segment) {
  RejectReason reason{};
  const bool valid = ValidateSegment(segment, spec_, &reason);
  const uint64_t steps = static_cast<uint64_t>(segment.steps) * segment.envs;
  if (!Account(segment, valid, reason, steps)) return;
  {
    std::lock_guard lock(mutex_);
    ++stats_.segments;
  }
  PushWithBackPressure(segments_, std::move(segment));
}

void LearnerInbox::OnEpisode(EpisodeSummaryMessage&& episode) {
  std::lock_guard lock(mutex_);
  if (episode.run_id != run_id_) {
    ++stats_.foreign_run;
    return;
  }
  if (episode.worker_id >= max_workers_) {
    ++stats_.rejected[static_cast<size_t>(RejectReason::kBadWorker)];
    ++stats_.rejected_total;
    return;
  }
  ++stats_.episodes;
  if (episodes_.size() >= kMaxPendingEpisodes) {
    ++stats_.episodes_overflow;
    return;
  }
  episodes_.push_back(std::move(episode));
}

void LearnerInbox::OnStatus(const WorkerStatusMessage& status) {
  std::lock_guard lock(mutex_);
  if (status.run_id != run_id_) {
    ++stats_.foreign_run;
    return;
  }
  if (status.worker_id >= max_workers_) {
    ++stats_.rejected[static_cast<size_t>(RejectReason::kBadWorker)];
    ++stats_.rejected_total;
    return;
  }
  ++stats_.statuses;
  WorkerRecord& w = Touch(status.worker_id, status.incarnation);
  if (status.incarnation == w.incarnation) {
    w.pid = status.pid;
    w.status = status;
    w.status_s = w.last_seen_s;
  }
}

void LearnerInbox::CountForeign() {
  std::lock_guard lock(mutex_);
  ++stats_.foreign_run;
}

size_t LearnerInbox::DrainTransitions(std::vector<TransitionBatch>* out, size_t max_batches,
                                      std::chrono::milliseconds wait) {
  return queue_.PopMany(out, max_batches, wait);
}

size_t LearnerInbox::DrainSegments(std::vector<RolloutSegment>* out, size_t max_segments,
                                   std::chrono::milliseconds wait) {
  return segments_.PopMany(out, max_segments, wait);
}

size_t LearnerInbox::DrainEpisodes(std::vector<EpisodeSummaryMessage>* out) {
  std::lock_guard lock(mutex_);
  const size_t n = episodes_.size();
  for (auto& e : episodes_) out->push_back(std::move(e));
  episodes_.clear();
  return n;
}

void LearnerInbox::SetLearnerVersion(uint64_t version) {
  std::lock_guard lock(mutex_);
  learner_version_ = version;
}

void LearnerInbox::UpdateStatesLocked(double now) {
  for (auto& [id, w] : workers_) {
    if (w.state == WorkerState::kAlive && now - w.last_seen_s > lost_after_s_) {
      w.state = WorkerState::kLost;
      ++w.times_lost;
    }
  }
}

std::vector<WorkerRecord> LearnerInbox::Workers() {
  std::lock_guard lock(mutex_);
  UpdateStatesLocked(Now());
  std::vector<WorkerRecord> out;
  out.reserve(workers_.size());
  for (const auto& [id, w] : workers_) out.push_back(w);
  return out;
}

InboxStats LearnerInbox::Stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace wingman::transport
