// The learner's stall detection (transport/learner_inbox.h) on an injected clock: a worker whose
// data stops is stalled after stalled_after_s of the learner's demand time, whatever its
// heartbeats do and however many workers there are; one whose data keeps arriving never is.
#include <gtest/gtest.h>

#include <functional>

#include "tests/transport/test_batches.h"
#include "transport/learner_inbox.h"

namespace wingman::transport {
namespace {

using testing::MakeBatch;
using namespace std::chrono_literals;

constexpr TransitionSpec kSpec{3, 2, 64};
constexpr double kLostAfter = 2, kStalledAfter = 10;

// An inbox on a clock that moves only when the test says, and one worker's samples.
class StallTest : public ::testing::Test {
 protected:
  StallTest()
      : inbox_("run", kSpec, 1024, Liveness{kLostAfter, kStalledAfter, [this] { return t_; }}) {}

  void Heartbeat(uint64_t incarnation = 1, SourceId source = kUnknownSource) {
    WorkerStatusMessage st;
    st.run_id = "run";
    st.worker_id = 3;
    st.incarnation = incarnation;
    st.pid = 100 + incarnation;
    inbox_.OnStatus(st, source);
  }
  void Data(uint64_t incarnation = 1, SourceId source = kUnknownSource) {
    inbox_.OnTransitions(MakeBatch("run", 3, sequence_++, 4, 3, incarnation), source);
  }
  // The learner waits for data for `seconds`, asking every 0.1 s (the clock moves with it), while
  // `each_step` runs after every ask.
  void Wait(double seconds, const std::function<void()>& each_step = {}) {
    for (int i = 0; i < static_cast<int>(seconds * 10 + 0.5); ++i) {
      t_ += 0.1;
      std::vector<TransitionBatch> out;
      inbox_.DrainTransitions(&out, 1024, 0ms);
      if (each_step) each_step();
    }
  }
  // A one-step rollout segment of `worker`, acted with `version`.
  void Segment(uint32_t worker, uint64_t version) {
    RolloutSegment g;
    g.run_id = "run";
    g.worker_id = worker;
    g.incarnation = 1;
    g.sequence = sequence_++;
    g.policy_version = version;
    g.obs_dim = 3;
    g.steps = g.envs = 1;
    g.obs = g.bootstrap_obs = {0.1f, 0.2f, 0.3f};
    g.actions = {1};
    g.rewards = g.behaviour_logp = g.values = {0.5f};
    g.terminal = g.truncated = {0};
    inbox_.OnSegment(std::move(g));
  }
  WorkerRecord Worker() { return inbox_.Workers().at(0); }
  // A step function that heartbeats every 0.3 s.
  std::function<void()> Heartbeats(uint64_t incarnation = 1, SourceId source = kUnknownSource) {
    return [this, incarnation, source, beat = 0]() mutable {
      if (++beat % 3 == 0) Heartbeat(incarnation, source);
    };
  }

  double t_ = 0;
  uint64_t sequence_ = 0;
  LearnerInbox inbox_;
};

TEST_F(StallTest, DataSilenceIsAStallEvenWhileHeartbeatsGoOn) {
  Heartbeat();
  Data();
  auto heartbeats = Heartbeats();
  Wait(kStalledAfter - 0.5, heartbeats);
  EXPECT_EQ(Worker().state, WorkerState::kAlive);
  Wait(1.0, heartbeats);
  WorkerRecord w = Worker();
  EXPECT_EQ(w.state, WorkerState::kStalled);
  EXPECT_EQ(w.times_stalled, 1u);
  EXPECT_EQ(w.times_lost, 0u);  // its heartbeats kept it from being lost
  // Heartbeats alone do not end a stall; data does.
  Wait(5, heartbeats);
  EXPECT_EQ(Worker().state, WorkerState::kStalled);
  EXPECT_EQ(Worker().times_stalled, 1u);
  Data();
  w = Worker();
  EXPECT_EQ(w.state, WorkerState::kAlive);
  EXPECT_EQ(w.times_back, 1u);
  EXPECT_EQ(w.times_stalled, 1u);
}

// The only worker, silent altogether: lost after lost_after_s, then stalled.
TEST_F(StallTest, AnOnlyWorkerSilentAltogetherIsLostThenStalled) {
  Heartbeat();
  Data();
  Wait(kLostAfter + 0.5);
  EXPECT_EQ(Worker().state, WorkerState::kLost);
  Wait(kStalledAfter - kLostAfter);
  const WorkerRecord w = Worker();
  EXPECT_EQ(w.state, WorkerState::kStalled);
  EXPECT_EQ(w.times_lost, 1u);
  EXPECT_EQ(w.times_stalled, 1u);
}

TEST_F(StallTest, AWorkerWhoseDataKeepsArrivingIsNeverLostNorStalled) {
  Data();  // no heartbeat at all: its data alone keeps it alive
  int step = 0;
  Wait(300, [&] {
    if (++step % 15 == 0) Data();  // every 1.5 s, under lost_after_s
    EXPECT_EQ(inbox_.Workers().at(0).state, WorkerState::kAlive);
  });
  const WorkerRecord w = Worker();
  EXPECT_EQ(w.times_lost, 0u);
  EXPECT_EQ(w.times_stalled, 0u);
}

// Time the learner spends elsewhere (an evaluation, a long update) does not count: nobody owes it
// data meanwhile.
TEST_F(StallTest, OnlyTheLearnersDemandTimeCounts) {
  Heartbeat();
  Data();
  auto heartbeats = Heartbeats();
  Wait(1, heartbeats);
  t_ += 600;  // a long evaluation: no Drain call, and the workers wait for new weights
  Heartbeat();
  EXPECT_EQ(Worker().state, WorkerState::kAlive);
  Wait(kStalledAfter - 2, heartbeats);
  EXPECT_LT(inbox_.DemandNow(), kStalledAfter);
  EXPECT_EQ(Worker().state, WorkerState::kAlive);
  Wait(2, heartbeats);
  EXPECT_EQ(Worker().state, WorkerState::kStalled);
}

// A2C / PPO: a worker that has sent its segment of the current version owes nothing while the
// learner waits for the others'; once a new version is out it owes that one's.
TEST_F(StallTest, ASegmentOfTheCurrentVersionOwesNothingUntilTheNext) {
  inbox_.SetLearnerVersion(7);
  Segment(3, 7);  // worker 3 has delivered version 7
  Segment(4, 6);  // worker 4's newest is of version 6: it owes version 7's
  auto state_of = [&](uint32_t id) {
    for (const WorkerRecord& w : inbox_.Workers()) {
      if (w.worker_id == id) return w.state;
    }
    return WorkerState::kLost;
  };
  Wait(kStalledAfter + 5, [&] {
    WorkerStatusMessage st;
    st.run_id = "run";
    st.incarnation = 1;
    for (uint32_t id : {3u, 4u}) {
      st.worker_id = id;
      inbox_.OnStatus(st);
    }
  });
  EXPECT_EQ(state_of(3), WorkerState::kAlive);
  EXPECT_EQ(state_of(4), WorkerState::kStalled);
  // Version 8 is out: worker 3 owes it from now on, not from its last segment.
  inbox_.SetLearnerVersion(8);
  Wait(kStalledAfter - 1);
  EXPECT_NE(state_of(3), WorkerState::kStalled);
  Wait(2);
  EXPECT_EQ(state_of(3), WorkerState::kStalled);
}

// The restarted process (a new source and incarnation, once the stalled owner is silent) takes
// the id back, is alive, and owes data only from its start.
TEST_F(StallTest, ARestartedWorkerGetsAFreshWindow) {
  const SourceId old_process{1}, new_process{2};
  Heartbeat(1, old_process);
  Data(1, old_process);
  Wait(kStalledAfter + 1);
  ASSERT_EQ(Worker().state, WorkerState::kStalled);
  Heartbeat(2, new_process);
  WorkerRecord w = Worker();
  EXPECT_EQ(w.state, WorkerState::kAlive);
  EXPECT_EQ(w.restarts, 1u);
  EXPECT_EQ(w.owner, new_process);
  EXPECT_EQ(w.pid, 102u);
  auto heartbeats = Heartbeats(2, new_process);
  Wait(kStalledAfter - 1, heartbeats);
  EXPECT_EQ(Worker().state, WorkerState::kAlive);
  Data(2, new_process);
  Wait(kStalledAfter - 1, heartbeats);
  EXPECT_EQ(Worker().state, WorkerState::kAlive);
  Wait(2, heartbeats);
  w = Worker();
  EXPECT_EQ(w.state, WorkerState::kStalled);
  EXPECT_EQ(w.times_stalled, 2u);
}

TEST(LearnerInboxStall, ZeroNeverStalls) {
  double t = 0;
  LearnerInbox inbox("run", kSpec, 16, Liveness{kLostAfter, 0, [&] { return t; }});
  inbox.OnTransitions(MakeBatch("run", 0, 0));
  for (int i = 0; i < 10000; ++i) {
    t += 0.1;
    std::vector<TransitionBatch> out;
    inbox.DrainTransitions(&out, 16, 0ms);
  }
  const WorkerRecord w = inbox.Workers().at(0);
  EXPECT_EQ(w.state, WorkerState::kLost);
  EXPECT_EQ(w.times_stalled, 0u);
}

TEST(LearnerInboxStall, NegativeBoundIsRefused) {
  EXPECT_THROW(LearnerInbox("run", kSpec, 16, Liveness{2, -1, {}}), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::transport
