#include "transport/learner_inbox.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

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
    case RejectReason::kForgedSequence:
      return "forged_sequence";
    case RejectReason::kCount:
      break;
  }
  return "unknown";
}

const char* ToString(WorkerState state) {
  switch (state) {
    case WorkerState::kAlive:
      return "alive";
    case WorkerState::kLost:
      return "lost";
    case WorkerState::kStalled:
      return "stalled";
  }
  return "unknown";
}

namespace {
// a + b, held at the largest value instead of wrapping.
uint64_t SaturatingAdd(uint64_t a, uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }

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
    : LearnerInbox(std::move(run_id), spec, capacity_batches, Liveness{lost_after_s, 0, {}},
                   max_workers) {}

LearnerInbox::LearnerInbox(std::string run_id, TransitionSpec spec, size_t capacity_batches,
                           Liveness liveness, uint32_t max_workers)
    : run_id_(std::move(run_id)),
      spec_(spec),
      liveness_(std::move(liveness)),
      lost_after_s_(liveness_.lost_after_s),
      max_workers_(max_workers),
      queue_(capacity_batches),
      segments_(capacity_batches) {
  if (spec.obs_dim == 0 || spec.num_actions == 0) {
    throw std::invalid_argument(
        "LearnerInbox: obs_dim and num_actions must be > 0, got obs_dim = " +
        std::to_string(spec.obs_dim) + ", num_actions = " + std::to_string(spec.num_actions));
  }
  if (!(liveness_.stalled_after_s >= 0)) {
    throw std::invalid_argument("LearnerInbox: stalled_after_s must be >= 0, got " +
                                std::to_string(liveness_.stalled_after_s));
  }
}

double LearnerInbox::Now() const {
  if (liveness_.clock) return liveness_.clock();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double LearnerInbox::DemandNow() const {
  std::lock_guard lock(mutex_);
  return demand_s_;
}

void LearnerInbox::NoteDemand() {
  const double now = Now();
  std::lock_guard lock(mutex_);
  if (last_demand_s_ >= 0) demand_s_ += std::clamp(now - last_demand_s_, 0.0, kMaxDemandStep);
  last_demand_s_ = now;
}

bool LearnerInbox::OwesNothing(const WorkerRecord& w) const {
  return w.segment_data && w.acting_version >= learner_version_;
}

void LearnerInbox::UpdateStateLocked(WorkerRecord& w, double now) {
  const double stalled_after = liveness_.stalled_after_s;
  if (w.state != WorkerState::kStalled && stalled_after > 0 && !OwesNothing(w) &&
      demand_s_ - w.data_demand_s > stalled_after) {
    if (w.state == WorkerState::kAlive && now - w.last_seen_s > lost_after_s_) ++w.times_lost;
    w.state = WorkerState::kStalled;
    ++w.times_stalled;
    spdlog::warn(
        "learner: worker {} stalled: no transitions or segments for {:.1f} s of the learner's "
        "waiting ({:.1f} s in all; last heard of {:.1f} s ago)",
        w.worker_id, demand_s_ - w.data_demand_s, now - w.last_data_s, now - w.last_seen_s);
    return;
  }
  if (w.state == WorkerState::kAlive && now - w.last_seen_s > lost_after_s_) {
    w.state = WorkerState::kLost;
    ++w.times_lost;
  }
}

WorkerRecord* LearnerInbox::Touch(uint32_t worker_id, uint64_t incarnation,
                                  const SourceId& source) {
  const double now = Now();
  auto [it, inserted] = workers_.try_emplace(worker_id);
  WorkerRecord& w = it->second;
  if (inserted) {
    w.worker_id = worker_id;
    w.incarnation = incarnation;
    w.owner = source;
    w.last_seen_s = now;
    w.last_data_s = now;  // a new worker owes data from now on
    w.data_demand_s = demand_s_;
    return &w;
  }
  if (source != w.owner) {
    // Another source may take the id only from an owner that is gone, and only as a new
    // incarnation (a restarted process); anything else speaks for a worker it is not.
    const bool owner_gone = now - w.last_seen_s > lost_after_s_;
    if (!owner_gone || incarnation == w.incarnation) {
      ++w.impersonations;
      ++stats_.impersonation;
      return nullptr;
    }
    w.owner = source;
    w.incarnation = incarnation;
    w.next_sequence = 0;
    w.have_sequence = false;
    ++w.restarts;
    RestartDataClock(w, now);
  } else if (incarnation > w.incarnation) {  // the worker restarted: its sequence restarts
    w.incarnation = incarnation;
    w.next_sequence = 0;
    w.have_sequence = false;
    ++w.restarts;
    RestartDataClock(w, now);
  }
  // The states are updated only when asked for (Workers()): a worker silent for longer than
  // lost_after_s whose next sample arrives before anyone asked was still lost for that time, and
  // is counted so. times_lost and times_back then count every silence, however short the gap
  // between two looks at the states (a restarted worker can be back within a second). A stalled
  // worker is back only with data (Account), not with a heartbeat.
  UpdateStateLocked(w, now);
  if (w.state == WorkerState::kLost) {
    w.state = WorkerState::kAlive;
    ++w.times_back;
  }
  w.last_seen_s = now;
  return &w;
}

template <class Sample>
bool LearnerInbox::Account(const Sample& sample, bool valid, RejectReason reason,
                           uint64_t transitions, const SourceId& source) {
  std::lock_guard lock(mutex_);
  if (sample.run_id != run_id_) {
    ++stats_.foreign_run;
    return false;
  }
  if (sample.worker_id >= max_workers_) {
    valid = false;
    reason = RejectReason::kBadWorker;
  }
  auto reject = [&](WorkerRecord* w, RejectReason r) {
    ++stats_.rejected[static_cast<size_t>(r)];
    ++stats_.rejected_total;
    if (w) ++w->rejected;
    return false;
  };
  if (!valid && reason == RejectReason::kBadWorker) return reject(nullptr, reason);
  WorkerRecord* w = Touch(sample.worker_id, sample.incarnation, source);
  if (!w) return false;  // impersonation, counted by Touch
  if (!valid) return reject(w, reason);
  if (sample.incarnation == w->incarnation) {
    if (!w->have_sequence) {
      // The first batch this learner sees of an incarnation sets the baseline: what was written
      // before this learner listened (a restarted learner) is not known to be lost.
      w->have_sequence = true;
      w->next_sequence = sample.sequence;
    }
    if (sample.sequence > w->next_sequence) {
      const uint64_t gap = sample.sequence - w->next_sequence;
      if (gap > kMaxSequenceGap) return reject(w, RejectReason::kForgedSequence);
      w->lost_batches = SaturatingAdd(w->lost_batches, gap);
      stats_.lost_batches = SaturatingAdd(stats_.lost_batches, gap);
    }
    if (sample.sequence >= w->next_sequence) w->next_sequence = sample.sequence + 1;
  }
  ++w->batches;
  w->last_data_s = w->last_seen_s;
  w->data_demand_s = demand_s_;
  w->segment_data = std::is_same_v<Sample, RolloutSegment>;
  if (w->state == WorkerState::kStalled) {
    w->state = WorkerState::kAlive;
    ++w->times_back;
    spdlog::info("learner: worker {} sends data again", w->worker_id);
  }
  w->transitions = SaturatingAdd(w->transitions, transitions);
  w->acting_version = sample.policy_version;
  w->policy_lag =
      learner_version_ > sample.policy_version ? learner_version_ - sample.policy_version : 0;
  if (w->policy_lag > w->max_policy_lag) w->max_policy_lag = w->policy_lag;
  ++stats_.batches;
  stats_.transitions = SaturatingAdd(stats_.transitions, transitions);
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

void LearnerInbox::OnTransitions(TransitionBatch&& batch, const SourceId& source) {
  RejectReason reason{};
  const bool valid = ValidateBatch(batch, spec_, &reason);
  if (!Account(batch, valid, reason, batch.count, source)) return;
  PushWithBackPressure(queue_, std::move(batch));
}

void LearnerInbox::OnSegment(RolloutSegment&& segment, const SourceId& source) {
  RejectReason reason{};
  const bool valid = ValidateSegment(segment, spec_, &reason);
  const uint64_t steps = static_cast<uint64_t>(segment.steps) * segment.envs;
  if (!Account(segment, valid, reason, steps, source)) return;
  {
    std::lock_guard lock(mutex_);
    ++stats_.segments;
  }
  PushWithBackPressure(segments_, std::move(segment));
}

void LearnerInbox::OnEpisode(EpisodeSummaryMessage&& episode, const SourceId& source) {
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
  // An episode of a worker the source does not own is impersonation; from the owner it is a sign
  // of life like any other sample. (No incarnation in an episode: the owner's is assumed.)
  auto it = workers_.find(episode.worker_id);
  if (it != workers_.end()) {
    if (!Touch(episode.worker_id, it->second.incarnation, source)) return;
  }
  ++stats_.episodes;
  if (episodes_.size() >= kMaxPendingEpisodes) {
    ++stats_.episodes_overflow;
    return;
  }
  episodes_.push_back(std::move(episode));
}

void LearnerInbox::OnStatus(const WorkerStatusMessage& status, const SourceId& source) {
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
  WorkerRecord* w = Touch(status.worker_id, status.incarnation, source);
  if (!w) return;  // impersonation, counted by Touch
  ++stats_.statuses;
  if (status.incarnation == w->incarnation) {
    w->pid = status.pid;
    w->status = status;
    w->status_s = w->last_seen_s;
  }
}

void LearnerInbox::CountForeign() {
  std::lock_guard lock(mutex_);
  ++stats_.foreign_run;
}

size_t LearnerInbox::DrainTransitions(std::vector<TransitionBatch>* out, size_t max_batches,
                                      std::chrono::milliseconds wait) {
  NoteDemand();
  return queue_.PopMany(out, max_batches, wait);
}

size_t LearnerInbox::DrainSegments(std::vector<RolloutSegment>* out, size_t max_segments,
                                   std::chrono::milliseconds wait) {
  NoteDemand();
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
  // Workers that owed nothing under the old version owe data of the new one from now on.
  for (auto& [id, w] : workers_) {
    if (OwesNothing(w) && w.acting_version < version) w.data_demand_s = demand_s_;
  }
  learner_version_ = version;
}

void LearnerInbox::UpdateStatesLocked(double now) {
  for (auto& [id, w] : workers_) UpdateStateLocked(w, now);
}

void LearnerInbox::RestartDataClock(WorkerRecord& w, double now) {
  w.last_data_s = now;
  w.data_demand_s = demand_s_;
  w.segment_data = false;
  if (w.state == WorkerState::kStalled) w.state = WorkerState::kLost;  // Touch makes it alive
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
