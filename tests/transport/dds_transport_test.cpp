// The DDS transport between separate participants (same process, own domain ids): everything sent
// arrives exactly once, invalid and foreign samples are counted, late joiners get the weights, and
// the learner sees a worker go and come back.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "tests/transport/exchange_test.h"
#include "tests/transport/test_batches.h"
#include "tests/transport/test_doubles.h"
#include "tests/transport/wait_for.h"
#include "transport/dummy_env.h"
#include "transport/learner_service.h"
#include "transport/transport_dds.h"
#include "transport/worker_loop.h"

namespace wingman::transport {
namespace {

using namespace std::chrono_literals;
using testing::CheckingPolicy;
using testing::CountingTrainer;
using testing::MakeBatch;

TransportOptions Options(uint32_t domain) {
  TransportOptions o;
  o.domain_id = domain;
  o.lost_after_s = 0.5;
  return o;
}

using testing::WaitFor;


TEST(DdsTransport, WorkersAndLearnerExchangeEverythingExactly) {
  const TransportOptions t = Options(161);
  auto learner = MakeDdsLearnerTransport(t, "run-dds", TransitionSpec{14, 5, 64});
  testing::ExpectExchangeIsExact({"run-dds", 2, 6000, 8, 20}, *learner,
                                 [&] { return MakeDdsWorkerTransport(t, "run-dds"); });
}

TEST(DdsTransport, LearnerRejectsAndCountsBadAndForeignSamples) {
  const TransportOptions t = Options(162);
  auto learner = MakeDdsLearnerTransport(t, "run-a", TransitionSpec{3, 2, 64});
  auto rogue = MakeDdsWorkerTransport(t, "run-a");
  // Wait for matching: a heartbeat arrives.
  WorkerStatusMessage st;
  st.run_id = "run-a";
  st.worker_id = 1;
  st.incarnation = 1;
  ASSERT_TRUE(WaitFor([&] {
    rogue->PublishStatus(st);
    return learner->inbox().Stats().statuses > 0;
  }));
  auto nan = MakeBatch("run-a", 1, 0);
  nan.obs[0] = std::nanf("");
  auto dims = MakeBatch("run-a", 1, 1, 4, 7);
  auto action = MakeBatch("run-a", 1, 2);
  action.actions[0] = 9;
  auto foreign = MakeBatch("run-b", 1, 3);  // another run id in this run's partition
  auto good = MakeBatch("run-a", 1, 4);
  auto next = MakeBatch("run-a", 1, 6);
  for (const auto* b : {&nan, &dims, &action, &foreign, &good, &next})
    ASSERT_TRUE(rogue->PublishTransitions(*b));
  ASSERT_TRUE(WaitFor([&] {
    const auto s = learner->inbox().Stats();
    return s.rejected_total == 3 && s.foreign_run == 1 && s.batches == 2;
  }));
  const auto s = learner->inbox().Stats();
  EXPECT_EQ(s.rejected[static_cast<size_t>(RejectReason::kNonFinite)], 1u);
  EXPECT_EQ(s.rejected[static_cast<size_t>(RejectReason::kBadShape)], 1u);
  EXPECT_EQ(s.rejected[static_cast<size_t>(RejectReason::kBadAction)], 1u);
  // The first good batch (sequence 4) sets the baseline, the next (6) leaves one lost.
  EXPECT_EQ(s.lost_batches, 1u);
}

// Another run on the same domain: its workers' writers are in its own DDS partition, so they
// never match this run's learner, and nothing of theirs is delivered, counted or held.
TEST(DdsTransport, AnotherRunsWorkersNeverMatchThisRunsLearner) {
  const TransportOptions t = Options(169);
  auto learner = MakeDdsLearnerTransport(t, "run-a", TransitionSpec{3, 2, 64});
  auto mine = MakeDdsWorkerTransport(t, "run-a");
  auto other = MakeDdsWorkerTransport(t, "run-b");
  ASSERT_TRUE(WaitFor([&] { return mine->LearnerConnected(); }));
  for (uint64_t s = 0; s < 50; ++s) other->PublishTransitions(MakeBatch("run-b", 1, s));
  ASSERT_TRUE(mine->PublishTransitions(MakeBatch("run-a", 1, 0)));
  ASSERT_TRUE(WaitFor([&] { return learner->inbox().Stats().batches == 1; }));
  EXPECT_FALSE(other->LearnerConnected());
  EXPECT_EQ(learner->inbox().Stats().foreign_run, 0u);
}

// A worker id belongs to the participant that first used it: a second participant writing
// under it is counted as impersonation, and the owner's counters do not move.
TEST(DdsTransport, ASecondParticipantCannotSpeakForAWorker) {
  const TransportOptions t = Options(168);
  auto learner = MakeDdsLearnerTransport(t, "run-i", TransitionSpec{3, 2, 64});
  auto real = MakeDdsWorkerTransport(t, "run-i");
  auto rogue = MakeDdsWorkerTransport(t, "run-i");
  WorkerStatusMessage st;
  st.run_id = "run-i";
  st.worker_id = 1;
  st.incarnation = 10;
  st.env_steps = 100;
  ASSERT_TRUE(WaitFor([&] {
    real->PublishStatus(st);
    return learner->inbox().Stats().statuses > 0;
  }));
  ASSERT_TRUE(WaitFor([&] { return rogue->LearnerConnected(); }));
  WorkerStatusMessage forged = st;
  forged.incarnation = 11;
  forged.env_steps = 1000000000000ull;
  ASSERT_TRUE(rogue->PublishStatus(forged));
  TransitionBatch b = MakeBatch("run-i", 1, 1000000000000ull, 4, 3, 10);
  ASSERT_TRUE(rogue->PublishTransitions(b));
  ASSERT_TRUE(WaitFor([&] { return learner->inbox().Stats().impersonation == 2; }));
  const WorkerRecord w = learner->inbox().Workers().at(0);
  EXPECT_EQ(w.incarnation, 10u);
  EXPECT_EQ(w.status.env_steps, 100u);
  EXPECT_EQ(w.restarts, 0u);
  EXPECT_EQ(w.batches, 0u);
  EXPECT_EQ(learner->inbox().Stats().lost_batches, 0u);
}

TEST(DdsTransport, LateJoinerGetsTheLatestWeightsAndIgnoresOtherRuns) {
  const TransportOptions t = Options(163);
  auto learner = MakeDdsLearnerTransport(t, "run-w", TransitionSpec{3, 2, 64});
  WeightsMessage w;
  w.run_id = "run-w";
  w.architecture = "mlp";
  w.params.assign(40000, 0.5f);  // 160 KB: fragmented
  for (uint64_t v = 1; v <= 5; ++v) {
    w.version = v;
    w.params[0] = static_cast<float>(v);
    ASSERT_TRUE(learner->PublishWeights(w));
  }
  auto late = MakeDdsWorkerTransport(t, "run-w");
  WeightsMessage got;
  ASSERT_TRUE(WaitFor([&] { return late->PollWeights(0, &got); }));
  EXPECT_EQ(got.version, 5u);  // KEEP_LAST 1: only the newest
  EXPECT_EQ(got.params.size(), 40000u);
  EXPECT_EQ(got.params[0], 5.f);

  // Weights of another run's learner on the same domain never reach this run's workers: that
  // learner is in another DDS partition. This run's next version does.
  auto other = MakeDdsLearnerTransport(t, "run-x", TransitionSpec{3, 2, 64});
  WeightsMessage x = w;
  x.run_id = "run-x";
  x.version = 9;
  ASSERT_TRUE(other->PublishWeights(x));
  w.version = 6;
  ASSERT_TRUE(learner->PublishWeights(w));
  ASSERT_TRUE(WaitFor([&] { return late->PollWeights(5, &got); }));
  EXPECT_EQ(got.version, 6u);
  EXPECT_EQ(got.run_id, "run-w");
  EXPECT_EQ(late->foreign_weights(), 0u);
  EXPECT_EQ(late->refused_weights(), 0u);
}

// A burst of versions, written by the learner's weights thread (transport.weights_async) or by
// the caller: a matched reader sees them in order, each whole (every parameter holds its own
// version: no sample mixes two), and the newest last.
class DdsWeightsBurst : public ::testing::TestWithParam<bool> {};

TEST_P(DdsWeightsBurst, AMatchedReaderSeesWholeVersionsInOrderEndingWithTheNewest) {
  TransportOptions t = Options(GetParam() ? 165 : 166);
  t.weights_async = GetParam();
  auto learner = MakeDdsLearnerTransport(t, "run-b", TransitionSpec{3, 2, 64});
  auto worker = MakeDdsWorkerTransport(t, "run-b");
  WeightsMessage w;
  w.run_id = "run-b";
  w.architecture = "mlp";
  w.version = 1;
  w.params.assign(19000, 1.f);
  ASSERT_TRUE(learner->PublishWeights(w));
  WeightsMessage got;
  ASSERT_TRUE(WaitFor([&] { return worker->PollWeights(0, &got); }));
  ASSERT_EQ(got.version, 1u);
  constexpr uint64_t kLast = 300;
  std::atomic<bool> done{false};
  std::vector<uint64_t> seen;  // read after the join
  std::atomic<uint64_t> newest_seen{1};
  bool whole = true;
  std::thread reader([&] {
    WeightsMessage m;
    uint64_t have = 1;
    while (have < kLast && !done) {
      if (!worker->PollWeights(have, &m)) {
        std::this_thread::sleep_for(100us);
        continue;
      }
      have = m.version;
      seen.push_back(m.version);
      newest_seen = m.version;
      for (float p : m.params) whole = whole && p == static_cast<float>(m.version);
    }
  });
  for (uint64_t v = 2; v <= kLast; ++v) {
    w.version = v;
    std::fill(w.params.begin(), w.params.end(), static_cast<float>(v));
    ASSERT_TRUE(learner->PublishWeights(w));
  }
  const bool newest = WaitFor([&] { return newest_seen == kLast; });
  done = true;
  reader.join();
  EXPECT_TRUE(newest);
  EXPECT_TRUE(whole);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end());  // no version twice
}

INSTANTIATE_TEST_SUITE_P(WeightsThread, DdsWeightsBurst, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "Async" : "Sync"; });

// While the learner's inbox is full and nothing drains it, the transitions wait in DDS (the
// worker is held back) and the heartbeats still get through: the drain thread does not sit in a
// blocked push (it once did, for up to 1024 samples, and at the replay ratio's pace heartbeats
// arrived 3-8 s late).
TEST(DdsTransport, HeartbeatsGetThroughWhileTheInboxIsFull) {
  TransportOptions t = Options(167);
  t.inbox_batches = 2;
  auto learner = MakeDdsLearnerTransport(t, "run-f", TransitionSpec{3, 2, 64});
  auto worker = MakeDdsWorkerTransport(t, "run-f");
  ASSERT_TRUE(WaitFor([&] { return worker->LearnerConnected(); }));
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> published{0};
  struct Flood {  // stopped and joined however the test ends
    std::atomic<bool>& stop;
    std::thread thread;
    ~Flood() {
      stop = true;
      thread.join();
    }
  } flood{stop, std::thread([&] {
            for (uint64_t seq = 0; !stop; ++seq) {
              while (!stop && !worker->PublishTransitions(MakeBatch("run-f", 1, seq))) {
              }
              ++published;
            }
          })};
  // More published than the inbox (2) and the writer's history (16) hold: the rest waits in the
  // learner's reader.
  ASSERT_TRUE(WaitFor([&] { return learner->inbox().queued_batches() == 2 && published > 100; }))
      << "published " << published << ", queued " << learner->inbox().queued_batches();
  WorkerStatusMessage st;
  st.run_id = "run-f";
  st.worker_id = 1;
  st.incarnation = 1;
  const uint64_t statuses_before = learner->inbox().Stats().statuses;
  for (uint64_t i = 1; i <= 5; ++i) {
    st.env_steps = i;
    ASSERT_TRUE(worker->PublishStatus(st));
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(WaitFor([&] {
    const auto w = learner->inbox().Workers();
    return learner->inbox().Stats().statuses >= statuses_before + 5 && !w.empty() &&
           w[0].status.env_steps == 5;
  }));
  EXPECT_EQ(learner->inbox().queued_batches(), 2u);  // still full, and nothing was dropped
  EXPECT_EQ(learner->inbox().Stats().lost_batches, 0u);
  EXPECT_GT(learner->inbox().Stats().queue_waits, 0u);
}

TEST(DdsTransport, LearnerSeesAWorkerGoLostAndComeBack) {
  const TransportOptions t = Options(164);
  auto learner = MakeDdsLearnerTransport(t, "run-l", TransitionSpec{3, 2, 64});
  auto beat = [&](WorkerTransport& w, uint64_t incarnation) {
    WorkerStatusMessage st;
    st.run_id = "run-l";
    st.worker_id = 3;
    st.incarnation = incarnation;
    st.pid = incarnation;
    return w.PublishStatus(st);
  };
  auto state = [&] {
    const auto ws = learner->inbox().Workers();
    return ws.empty() ? WorkerRecord{} : ws[0];
  };
  {
    auto first = MakeDdsWorkerTransport(t, "run-l");
    ASSERT_TRUE(WaitFor([&] {
      beat(*first, 10);
      return state().pid == 10;
    }));
  }  // the worker goes away
  ASSERT_TRUE(WaitFor([&] { return state().state == WorkerState::kLost; }));
  auto second = MakeDdsWorkerTransport(t, "run-l");
  ASSERT_TRUE(WaitFor([&] {
    beat(*second, 20);
    return state().state == WorkerState::kAlive && state().pid == 20;
  }));
  const WorkerRecord w = state();
  EXPECT_EQ(w.times_lost, 1u);
  EXPECT_EQ(w.times_back, 1u);
  EXPECT_EQ(w.restarts, 1u);
}

}  // namespace
}  // namespace wingman::transport
