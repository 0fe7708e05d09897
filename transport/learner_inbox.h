// Where every sample the learner receives arrives, whatever the transport: it ignores samples of
// other runs, rejects invalid ones (per reason), counts per-worker sequence gaps as lost batches,
// follows each worker through its samples (alive / lost / back) and its policy lag, and hands
// valid batches to the training loop through a bounded queue.
//
// Lost and stalled: a worker none of whose samples (heartbeat, data, episode) arrived for
// lost_after_s is lost. A worker whose data (transitions or rollout segments) has not arrived for
// stalled_after_s of demand time is stalled, whatever its heartbeats say and however many other
// workers there are: demand time is the time the training loop spends asking for data (the Drain
// calls), so an evaluation or a long update does not count. A worker whose newest data is a
// rollout segment of the learner's current version owes nothing until the next version (A2C and
// PPO workers send a quota per version, then wait for new weights): its clock starts when the
// learner publishes one. Transitions (DQN family) and A3C segments are owed all the time (an A3C
// segment is an update, so a new version). A stalled worker is alive as a process but lost to
// training (a transport that stopped delivering its samples, a process stopped or hung); `wingman
// launch` restarts it (launch/stall_watch.h). A worker whose data keeps arriving is never lost nor
// stalled.
//
// Identity: a worker id belongs to the source (over DDS: the GUID prefix of the writing
// participant, from SampleInfo, never from the payload) that first sent a sample with it. A sample
// with that id from another source is counted as impersonation and touches none of the worker's
// counters, unless the owner is gone (silent for longer than lost_after_s) and the sample carries
// another incarnation: that is the worker restarted (a new process, a new participant), and the
// id passes to the new source. A live worker's id is never taken over.
// Sequence gaps are bounded: a gap above kMaxSequenceGap cannot come from a real worker (it would
// have written that many batches) and is rejected as forged, so that no single sample can make a
// counter jump or wrap.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "common/messages.h"
#include "transport/bounded_queue.h"

namespace wingman::transport {

// What a valid TransitionBatch looks like for this learner.
struct TransitionSpec {
  uint32_t obs_dim = 0;
  uint32_t num_actions = 0;
  uint32_t max_count = 4096;  // transitions per batch
  uint32_t max_segment_steps = 1u << 20;  // T * E of one rollout segment
};

enum class RejectReason { kBadShape, kNonFinite, kBadAction, kBadWorker, kForgedSequence, kCount };
// bad_shape | non_finite | bad_action | bad_worker | forged_sequence
const char* ToString(RejectReason reason);

// Who sent a sample, as the transport knows it (DDS: the 12-byte GUID prefix of the writing
// participant). All zero: unknown (the in-process transport), and no ownership is checked.
using SourceId = std::array<uint8_t, 12>;
inline constexpr SourceId kUnknownSource{};

// The largest sequence gap a real worker can leave: batches written while the learner did not
// take them (a restarted learner) stay far below it.
inline constexpr uint64_t kMaxSequenceGap = 1u << 20;

// Checks a batch against `spec`; returns true if valid, else sets *reason.
bool ValidateBatch(const TransitionBatch& batch, const TransitionSpec& spec, RejectReason* reason);
// The same for a rollout segment (sizes of every [T, E] array, finite values, actions in range);
// the on-policy learner checks it again against its network (learner/rollout.h CheckSegment).
bool ValidateSegment(const RolloutSegment& segment, const TransitionSpec& spec,
                     RejectReason* reason);

enum class WorkerState { kAlive, kLost, kStalled };
const char* ToString(WorkerState state);  // alive | lost | stalled

// How the inbox judges its workers' liveness.
struct Liveness {
  double lost_after_s = 2;     // no sample at all for this long: lost
  double stalled_after_s = 0;  // no data for this long of demand time: stalled (0: never)
  // Seconds on a monotonic clock; empty: the steady clock, from the inbox's construction. Tests
  // inject one that moves only when they say.
  std::function<double()> clock;
};

struct WorkerRecord {
  uint32_t worker_id = 0;
  WorkerState state = WorkerState::kAlive;
  uint64_t incarnation = 0;  // current incarnation (process start)
  uint64_t pid = 0;
  double last_seen_s = 0;  // inbox clock, seconds
  uint64_t batches = 0;
  uint64_t transitions = 0;
  uint64_t lost_batches = 0;  // sequence gaps
  uint64_t rejected = 0;
  uint64_t restarts = 0;        // incarnation changes
  uint64_t times_lost = 0;      // alive -> lost: every silence longer than lost_after_s
  uint64_t times_back = 0;      // lost or stalled -> alive again
  uint64_t times_stalled = 0;   // -> stalled: every data silence longer than stalled_after_s
  double last_data_s = 0;       // inbox clock when its last accepted data sample arrived
  double data_demand_s = 0;     // demand clock then (or since when it owes data: see above)
  bool segment_data = false;    // its newest data is a rollout segment
  uint64_t acting_version = 0;  // policy version of its last batch
  uint64_t policy_lag = 0;      // learner version - acting version, at its last batch
  uint64_t max_policy_lag = 0;
  uint64_t next_sequence = 0;  // expected sequence of the next batch of this incarnation
  bool have_sequence = false;  // a batch of this incarnation was seen (next_sequence is set)
  SourceId owner{};            // the source this id belongs to
  uint64_t impersonations = 0;  // samples with this id from another source (none counted above)
  WorkerStatusMessage status;  // last heartbeat
  double status_s = 0;         // inbox clock when it arrived
};

struct InboxStats {
  uint64_t batches = 0;  // accepted (transition batches and rollout segments)
  uint64_t transitions = 0;  // transitions in them (T * E per segment)
  uint64_t segments = 0;     // accepted rollout segments (on-policy runs)
  uint64_t foreign_run = 0;  // samples of another run (all topics), ignored
  std::array<uint64_t, static_cast<size_t>(RejectReason::kCount)> rejected{};
  uint64_t rejected_total = 0;
  uint64_t lost_batches = 0;
  uint64_t impersonation = 0;  // samples of a worker id from a source that does not own it
  uint64_t episodes = 0;
  uint64_t statuses = 0;
  uint64_t queue_waits = 0;  // the receive side found the queue full and waited (back-pressure)
  uint64_t episodes_overflow = 0;  // episode summaries dropped because nobody drained them
};

class LearnerInbox {
 public:
  LearnerInbox(std::string run_id, TransitionSpec spec, size_t capacity_batches,
               double lost_after_s, uint32_t max_workers = 4096);
  LearnerInbox(std::string run_id, TransitionSpec spec, size_t capacity_batches, Liveness liveness,
               uint32_t max_workers = 4096);

  // Called by the transport's receive side. OnTransitions blocks while the queue is full
  // (back-pressure) until there is room or the inbox is closed.
  // `source`: who wrote the sample (kUnknownSource: not checked).
  void OnTransitions(TransitionBatch&& batch, const SourceId& source = kUnknownSource);
  // The same for the on-policy learners' rollout segments (one sequence per worker incarnation:
  // a worker sends either transitions or segments).
  void OnSegment(RolloutSegment&& segment, const SourceId& source = kUnknownSource);
  // For a receive side that leaves samples in the transport while the queue is full (the DDS
  // reader's history, so that DDS holds the writers back), free to handle heartbeats meanwhile:
  // whether OnTransitions / OnSegment would find room now (with one producer: will find it).
  bool HasTransitionRoom() const { return queue_.size() < queue_.capacity(); }
  bool HasSegmentRoom() const { return segments_.size() < segments_.capacity(); }
  // Waits up to `timeout` for room, counted as a queue wait; true when there is room.
  bool WaitForTransitionRoom(std::chrono::milliseconds timeout);
  bool WaitForSegmentRoom(std::chrono::milliseconds timeout);
  void OnEpisode(EpisodeSummaryMessage&& episode, const SourceId& source = kUnknownSource);
  void OnStatus(const WorkerStatusMessage& status, const SourceId& source = kUnknownSource);
  // Samples of other topics the transport saw with a foreign run id.
  void CountForeign();

  // The training loop: moves up to `max_batches` valid batches into *out (waits up to `wait`).
  size_t DrainTransitions(std::vector<TransitionBatch>* out, size_t max_batches,
                          std::chrono::milliseconds wait);
  size_t DrainSegments(std::vector<RolloutSegment>* out, size_t max_segments,
                       std::chrono::milliseconds wait);
  size_t DrainEpisodes(std::vector<EpisodeSummaryMessage>* out);

  void SetLearnerVersion(uint64_t version);
  // Updates alive / lost / stalled from the time since each worker was last heard of and since
  // its last data, then returns all.
  std::vector<WorkerRecord> Workers();
  InboxStats Stats() const;
  size_t queued_batches() const { return queue_.size() + segments_.size(); }
  void Close() {
    queue_.Close();
    segments_.Close();
  }

  const std::string& run_id() const { return run_id_; }
  const TransitionSpec& spec() const { return spec_; }
  double Now() const;        // seconds since the inbox was made (or the injected clock)
  double DemandNow() const;  // the demand clock: seconds the training loop has asked for data
  double stalled_after_s() const { return liveness_.stalled_after_s; }

 private:
  // The worker's record if `source` may speak for it (owner, first sender or a restart after the
  // owner left), refreshed; nullptr (counted as impersonation) otherwise. mutex_ held.
  WorkerRecord* Touch(uint32_t worker_id, uint64_t incarnation, const SourceId& source);
  // Run id, validity, sequence gap and lag bookkeeping of one sample; false if it is not queued.
  template <class Sample>
  bool Account(const Sample& sample, bool valid, RejectReason reason, uint64_t transitions,
               const SourceId& source);
  template <class Sample>
  void PushWithBackPressure(BoundedQueue<Sample>& queue, Sample&& sample);
  void CountQueueWait();  // takes mutex_
  void UpdateStatesLocked(double now);
  // lost / stalled from the silences up to `now`; a sample about to refresh it comes after.
  void UpdateStateLocked(WorkerRecord& w, double now);
  // The training loop asked for data: the demand clock moves on by the time since it last did,
  // at most kMaxDemandStep (a longer gap was spent on something else: evaluation, checkpoint).
  void NoteDemand();
  // A new incarnation owes data from now on. mutex_ held.
  void RestartDataClock(WorkerRecord& w, double now);
  // Its newest data is a segment of the current version: nothing is owed yet. mutex_ held.
  bool OwesNothing(const WorkerRecord& w) const;

  const std::string run_id_;
  const TransitionSpec spec_;
  const Liveness liveness_;
  const double lost_after_s_;
  const uint32_t max_workers_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  BoundedQueue<TransitionBatch> queue_;
  BoundedQueue<RolloutSegment> segments_;
  mutable std::mutex mutex_;
  std::map<uint32_t, WorkerRecord> workers_;
  InboxStats stats_;
  uint64_t learner_version_ = 0;
  double demand_s_ = 0;        // the demand clock
  double last_demand_s_ = -1;  // inbox clock of the last Drain call (-1: none yet)
  static constexpr double kMaxDemandStep = 0.5;
  std::vector<EpisodeSummaryMessage> episodes_;
  static constexpr size_t kMaxPendingEpisodes = 100000;
};

}  // namespace wingman::transport
