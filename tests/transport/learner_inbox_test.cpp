#include "transport/learner_inbox.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "tests/transport/test_batches.h"

namespace wingman::transport {
namespace {

using testing::MakeBatch;
using namespace std::chrono_literals;

constexpr TransitionSpec kSpec{3, 2, 64};

size_t Rejected(const LearnerInbox& inbox, RejectReason r) {
  return inbox.Stats().rejected[static_cast<size_t>(r)];
}

TEST(LearnerInbox, AcceptsValidBatchesAndHandsThemOverInOrder) {
  LearnerInbox inbox("run", kSpec, 16, 10.0);
  inbox.OnTransitions(MakeBatch("run", 0, 0));
  inbox.OnTransitions(MakeBatch("run", 0, 1));
  std::vector<TransitionBatch> out;
  ASSERT_EQ(inbox.DrainTransitions(&out, 10, 0ms), 2u);
  EXPECT_EQ(out[0].sequence, 0u);
  EXPECT_EQ(out[1].sequence, 1u);
  EXPECT_EQ(out[1].rewards, MakeBatch("run", 0, 1).rewards);
  const InboxStats s = inbox.Stats();
  EXPECT_EQ(s.batches, 2u);
  EXPECT_EQ(s.transitions, 8u);
  EXPECT_EQ(s.lost_batches, 0u);
  EXPECT_EQ(s.rejected_total, 0u);
}

TEST(LearnerInbox, IgnoresAndCountsSamplesOfAnotherRun) {
  LearnerInbox inbox("run-a", kSpec, 16, 10.0);
  inbox.OnTransitions(MakeBatch("run-b", 0, 0));
  EpisodeSummaryMessage e;
  e.run_id = "run-b";
  inbox.OnEpisode(std::move(e));
  WorkerStatusMessage st;
  st.run_id = "run-b";
  inbox.OnStatus(st);
  std::vector<TransitionBatch> out;
  EXPECT_EQ(inbox.DrainTransitions(&out, 10, 0ms), 0u);
  EXPECT_EQ(inbox.Stats().foreign_run, 3u);
  EXPECT_TRUE(inbox.Workers().empty());
}

TEST(LearnerInbox, RejectsInvalidSamplesPerReason) {
  LearnerInbox inbox("run", kSpec, 16, 10.0, /*max_workers=*/8);
  auto nan_obs = MakeBatch("run", 0, 0);
  nan_obs.obs[2] = std::nanf("");
  auto inf_reward = MakeBatch("run", 0, 1);
  inf_reward.rewards[0] = INFINITY;
  auto inf_next = MakeBatch("run", 0, 2);
  inf_next.next_obs[5] = -INFINITY;
  auto wrong_dim = MakeBatch("run", 0, 3, 4, /*obs_dim=*/5);
  auto short_actions = MakeBatch("run", 0, 4);
  short_actions.actions.pop_back();
  auto empty = MakeBatch("run", 0, 5, 0);
  auto too_many = MakeBatch("run", 0, 6, 65);
  auto negative_action = MakeBatch("run", 0, 7);
  negative_action.actions[1] = -1;
  auto big_action = MakeBatch("run", 0, 8);
  big_action.actions[0] = 2;  // num_actions = 2
  auto bad_worker = MakeBatch("run", 8, 0);
  for (auto* b : {&nan_obs, &inf_reward, &inf_next, &wrong_dim, &short_actions, &empty, &too_many,
                  &negative_action, &big_action, &bad_worker}) {
    inbox.OnTransitions(std::move(*b));
  }
  EXPECT_EQ(Rejected(inbox, RejectReason::kNonFinite), 3u);
  EXPECT_EQ(Rejected(inbox, RejectReason::kBadShape), 4u);
  EXPECT_EQ(Rejected(inbox, RejectReason::kBadAction), 2u);
  EXPECT_EQ(Rejected(inbox, RejectReason::kBadWorker), 1u);
  EXPECT_EQ(inbox.Stats().rejected_total, 10u);
  EXPECT_EQ(inbox.Stats().batches, 0u);
  std::vector<TransitionBatch> out;
  EXPECT_EQ(inbox.DrainTransitions(&out, 100, 0ms), 0u);
  const auto workers = inbox.Workers();
  ASSERT_EQ(workers.size(), 1u);  // worker 8 is out of range and not tracked
  EXPECT_EQ(workers[0].rejected, 9u);
}

TEST(LearnerInbox, CountsSequenceGapsPerWorkerAsLost) {
  LearnerInbox inbox("run", kSpec, 64, 10.0);
  for (uint64_t seq : {0, 1, 4, 5, 9}) inbox.OnTransitions(MakeBatch("run", 1, seq));
  for (uint64_t seq : {0, 1, 2}) inbox.OnTransitions(MakeBatch("run", 2, seq));
  const auto workers = inbox.Workers();
  ASSERT_EQ(workers.size(), 2u);
  EXPECT_EQ(workers[0].lost_batches, 2u + 3u);  // 2,3 and 6,7,8
  EXPECT_EQ(workers[1].lost_batches, 0u);
  EXPECT_EQ(inbox.Stats().lost_batches, 5u);
}

TEST(LearnerInbox, AWorkerRestartRestartsItsSequenceWithoutCountingLosses) {
  LearnerInbox inbox("run", kSpec, 64, 10.0);
  for (uint64_t seq : {0, 1, 2, 3}) inbox.OnTransitions(MakeBatch("run", 0, seq, 4, 3, 100));
  for (uint64_t seq : {0, 1}) inbox.OnTransitions(MakeBatch("run", 0, seq, 4, 3, 200));
  // A late batch of the old incarnation is data, but does not disturb the new sequence.
  inbox.OnTransitions(MakeBatch("run", 0, 4, 4, 3, 100));
  inbox.OnTransitions(MakeBatch("run", 0, 2, 4, 3, 200));
  const auto w = inbox.Workers().at(0);
  EXPECT_EQ(w.restarts, 1u);
  EXPECT_EQ(w.incarnation, 200u);
  EXPECT_EQ(w.lost_batches, 0u);
  EXPECT_EQ(w.batches, 8u);
}

TEST(LearnerInbox, TracksPolicyLag) {
  LearnerInbox inbox("run", kSpec, 64, 10.0);
  inbox.SetLearnerVersion(7);
  auto b = MakeBatch("run", 3, 0);
  b.policy_version = 4;
  inbox.OnTransitions(std::move(b));
  auto c = MakeBatch("run", 3, 1);
  c.policy_version = 6;
  inbox.OnTransitions(std::move(c));
  const auto w = inbox.Workers().at(0);
  EXPECT_EQ(w.policy_lag, 1u);
  EXPECT_EQ(w.max_policy_lag, 3u);
  EXPECT_EQ(w.acting_version, 6u);
}

TEST(LearnerInbox, WorkerIsLostWhenSilentAndBackWhenHeardAgain) {
  double t = 0;  // the inbox's clock, moved by the test
  LearnerInbox inbox("run", kSpec, 64, Liveness{/*lost_after_s=*/0.05, 0, [&] { return t; }});
  WorkerStatusMessage st;
  st.run_id = "run";
  st.worker_id = 5;
  st.incarnation = 1;
  st.pid = 1234;
  inbox.OnStatus(st);
  EXPECT_EQ(inbox.Workers().at(0).state, WorkerState::kAlive);
  EXPECT_EQ(inbox.Workers().at(0).pid, 1234u);
  t += 0.049;
  EXPECT_EQ(inbox.Workers().at(0).state, WorkerState::kAlive);
  t += 0.071;
  auto w = inbox.Workers().at(0);
  EXPECT_EQ(w.state, WorkerState::kLost);
  EXPECT_EQ(w.times_lost, 1u);
  inbox.OnStatus(st);
  w = inbox.Workers().at(0);
  EXPECT_EQ(w.state, WorkerState::kAlive);
  EXPECT_EQ(w.times_back, 1u);
}

// A silence nobody looked at (no Workers() call while it lasted) still counts as lost and back:
// a restarted worker may be heard again before the next look at the states.
TEST(LearnerInbox, ASilenceNobodyLookedAtIsStillCountedLostAndBack) {
  double t = 0;
  LearnerInbox inbox("run", kSpec, 64, Liveness{/*lost_after_s=*/0.05, 0, [&] { return t; }});
  WorkerStatusMessage st;
  st.run_id = "run";
  st.worker_id = 5;
  st.incarnation = 1;
  inbox.OnStatus(st);
  t += 0.12;
  st.incarnation = 2;  // a new process of the same worker
  inbox.OnStatus(st);
  const auto w = inbox.Workers().at(0);
  EXPECT_EQ(w.state, WorkerState::kAlive);
  EXPECT_EQ(w.times_lost, 1u);
  EXPECT_EQ(w.times_back, 1u);
  EXPECT_EQ(w.restarts, 1u);
  // Heard again within lost_after_s: no new transition.
  t += 0.04;
  inbox.OnStatus(st);
  EXPECT_EQ(inbox.Workers().at(0).times_lost, 1u);
}

TEST(LearnerInbox, FullQueueBlocksTheProducerInsteadOfDropping) {
  LearnerInbox inbox("run", kSpec, /*capacity=*/2, 10.0);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (uint64_t s = 0; s < 5; ++s) {
      inbox.OnTransitions(MakeBatch("run", 0, s));
      ++pushed;
    }
  });
  while (pushed.load() < 2) std::this_thread::yield();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(pushed.load(), 2);  // the third push waits for room, it is not dropped
  EXPECT_EQ(inbox.queued_batches(), 2u);
  std::vector<TransitionBatch> out;
  while (out.size() < 5) inbox.DrainTransitions(&out, 10, 100ms);
  producer.join();
  for (size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].sequence, i);
  EXPECT_EQ(inbox.Stats().lost_batches, 0u);
}

TEST(LearnerInbox, SaysWhenThereIsRoomAndWakesAWaiterWhenTheLearnerDrains) {
  LearnerInbox inbox("run", kSpec, /*capacity=*/2, 10.0);
  EXPECT_TRUE(inbox.HasTransitionRoom());
  inbox.OnTransitions(MakeBatch("run", 0, 0));
  inbox.OnTransitions(MakeBatch("run", 0, 1));
  EXPECT_FALSE(inbox.HasTransitionRoom());
  EXPECT_TRUE(inbox.HasSegmentRoom());              // its own queue
  EXPECT_FALSE(inbox.WaitForTransitionRoom(20ms));  // nobody drains: no room after the wait
  std::atomic<bool> room{false};
  std::thread receiver([&] { room = inbox.WaitForTransitionRoom(10s); });
  std::vector<TransitionBatch> out;
  inbox.DrainTransitions(&out, 1, 0ms);
  receiver.join();  // woken by the drain, long before 10 s
  EXPECT_TRUE(room.load());
  EXPECT_TRUE(inbox.HasTransitionRoom());
  EXPECT_EQ(inbox.Stats().queue_waits, 2u);
  inbox.Close();
  EXPECT_FALSE(inbox.WaitForTransitionRoom(10s));  // closed: no room, and no wait
}

// Worker ids belong to the source that first sent them (over DDS: the writing participant).
constexpr SourceId kWorkerA{1, 2, 3};
constexpr SourceId kWorkerB{4, 5, 6};
constexpr SourceId kRogue{9, 9, 9};

WorkerStatusMessage Status(uint32_t id, uint64_t incarnation, uint64_t env_steps) {
  WorkerStatusMessage st;
  st.run_id = "run";
  st.worker_id = id;
  st.incarnation = incarnation;
  st.env_steps = env_steps;
  st.pid = 100 + id;
  return st;
}

TEST(LearnerInbox, AnImpersonatorTouchesNoneOfTheWorkersCounters) {
  LearnerInbox inbox("run", kSpec, 64, 10.0);
  inbox.OnStatus(Status(0, 7, 1000), kWorkerA);
  inbox.OnTransitions(MakeBatch("run", 0, 0, 4, 3, 7), kWorkerA);
  inbox.OnTransitions(MakeBatch("run", 0, 1, 4, 3, 7), kWorkerA);
  // Forged restart, forged heartbeat, forged sequence, forged episode: none from the owner.
  inbox.OnStatus(Status(0, 8, 1000000000000ull), kRogue);
  inbox.OnStatus(Status(0, UINT64_MAX, 1), kRogue);
  inbox.OnTransitions(MakeBatch("run", 0, 1000000000000ull, 4, 3, 7), kRogue);
  inbox.OnTransitions(MakeBatch("run", 0, 5, 4, 3, 8), kRogue);
  EpisodeSummaryMessage e;
  e.run_id = "run";
  e.worker_id = 0;
  inbox.OnEpisode(std::move(e), kRogue);
  // The real worker goes on as before.
  inbox.OnTransitions(MakeBatch("run", 0, 2, 4, 3, 7), kWorkerA);
  inbox.OnStatus(Status(0, 7, 2000), kWorkerA);
  const InboxStats s = inbox.Stats();
  EXPECT_EQ(s.impersonation, 5u);
  EXPECT_EQ(s.lost_batches, 0u);
  EXPECT_EQ(s.batches, 3u);
  EXPECT_EQ(s.episodes, 0u);
  EXPECT_EQ(s.rejected_total, 0u);
  const WorkerRecord w = inbox.Workers().at(0);
  EXPECT_EQ(w.incarnation, 7u);
  EXPECT_EQ(w.restarts, 0u);
  EXPECT_EQ(w.batches, 3u);
  EXPECT_EQ(w.transitions, 12u);
  EXPECT_EQ(w.lost_batches, 0u);
  EXPECT_EQ(w.status.env_steps, 2000u);
  EXPECT_EQ(w.pid, 100u);
  EXPECT_EQ(w.impersonations, 5u);
  EXPECT_EQ(w.state, WorkerState::kAlive);
  std::vector<TransitionBatch> out;
  EXPECT_EQ(inbox.DrainTransitions(&out, 10, 0ms), 3u);
}

TEST(LearnerInbox, ARestartedWorkerTakesItsIdOnceTheOldProcessIsSilent) {
  double t = 0;
  LearnerInbox inbox("run", kSpec, 64, Liveness{/*lost_after_s=*/0.05, 0, [&] { return t; }});
  inbox.OnTransitions(MakeBatch("run", 0, 0, 4, 3, 1), kWorkerA);
  // A new process (new participant, new incarnation) while the old one still speaks: refused.
  inbox.OnStatus(Status(0, 2, 0), kWorkerB);
  EXPECT_EQ(inbox.Stats().impersonation, 1u);
  t += 0.04;  // within lost_after_s of the old process's last sample: still refused
  inbox.OnStatus(Status(0, 2, 0), kWorkerB);
  EXPECT_EQ(inbox.Stats().impersonation, 2u);
  t += 0.08;  // the old process is silent for longer than lost_after_s
  inbox.OnStatus(Status(0, 2, 0), kWorkerB);
  inbox.OnTransitions(MakeBatch("run", 0, 0, 4, 3, 2), kWorkerB);
  WorkerRecord w = inbox.Workers().at(0);
  EXPECT_EQ(w.owner, kWorkerB);
  EXPECT_EQ(w.restarts, 1u);
  EXPECT_EQ(w.incarnation, 2u);
  EXPECT_EQ(w.batches, 2u);
  EXPECT_EQ(w.lost_batches, 0u);
  // The old process's writer, should it speak again, is now the impersonator.
  inbox.OnTransitions(MakeBatch("run", 0, 1, 4, 3, 1), kWorkerA);
  EXPECT_EQ(inbox.Stats().impersonation, 3u);
  EXPECT_EQ(inbox.Workers().at(0).batches, 2u);
}

TEST(LearnerInbox, ASequenceGapNoWriterCouldLeaveIsRejectedAsForged) {
  LearnerInbox inbox("run", kSpec, 64, 10.0);
  inbox.OnTransitions(MakeBatch("run", 0, 0), kWorkerA);
  inbox.OnTransitions(MakeBatch("run", 0, 1000000000000ull), kWorkerA);
  inbox.OnTransitions(MakeBatch("run", 0, UINT64_MAX), kWorkerA);
  inbox.OnTransitions(MakeBatch("run", 0, 3), kWorkerA);  // two real losses
  const InboxStats s = inbox.Stats();
  EXPECT_EQ(Rejected(inbox, RejectReason::kForgedSequence), 2u);
  EXPECT_EQ(s.lost_batches, 2u);
  EXPECT_EQ(inbox.Workers().at(0).lost_batches, 2u);
  EXPECT_EQ(inbox.Workers().at(0).batches, 2u);
}

// A learner that starts (or restarts) while a worker is at sequence 5000 does not count the
// batches written before it listened as lost.
TEST(LearnerInbox, TheFirstBatchOfAnIncarnationSetsTheSequenceBaseline) {
  LearnerInbox inbox("run", kSpec, 64, 10.0);
  inbox.OnTransitions(MakeBatch("run", 0, 5000), kWorkerA);
  inbox.OnTransitions(MakeBatch("run", 0, 5001), kWorkerA);
  EXPECT_EQ(inbox.Stats().lost_batches, 0u);
}

TEST(LearnerInbox, EveryValidSampleOfTheOwnerKeepsItAlive) {
  double t = 0;
  LearnerInbox inbox("run", kSpec, 64, Liveness{/*lost_after_s=*/0.5, 0, [&] { return t; }});
  inbox.OnStatus(Status(0, 1, 0), kWorkerA);
  // No heartbeat for 1.1 s (twice lost_after_s), but a batch every 25 ms: never lost.
  for (uint64_t i = 0; i < 44; ++i) {
    inbox.OnTransitions(MakeBatch("run", 0, i), kWorkerA);
    EXPECT_EQ(inbox.Workers().at(0).state, WorkerState::kAlive);
    t += 0.025;
  }
  EXPECT_EQ(inbox.Workers().at(0).times_lost, 0u);
  t += 0.51;  // then silence: lost
  EXPECT_EQ(inbox.Workers().at(0).state, WorkerState::kLost);
}

TEST(LearnerInbox, RejectsAnImpossibleSpec) {
  EXPECT_THROW(LearnerInbox("run", TransitionSpec{0, 2, 64}, 4, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::transport
