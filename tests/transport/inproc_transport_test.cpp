#include "transport/inproc_transport.h"

#include <gtest/gtest.h>

#include <thread>

#include "tests/transport/exchange_test.h"
#include "tests/transport/test_doubles.h"
#include "transport/dummy_env.h"
#include "transport/learner_service.h"
#include "transport/worker_loop.h"

namespace wingman::transport {
namespace {

using testing::CheckingPolicy;
using testing::CountingTrainer;

TEST(DummyEnv, IsDeterministicUnderItsSeed) {
  DummyEnvOptions o;
  o.num_envs = 3;
  o.seed = 9;
  DummyEnv a(o), b(o);
  std::vector<float> oa(3 * 14), ob(3 * 14), na(3 * 14), nb(3 * 14), ra(3), rb(3);
  std::vector<uint8_t> ta(3), tb(3), ua(3), ub(3);
  std::vector<EpisodeEnd> ea, eb;
  a.Reset(oa.data());
  b.Reset(ob.data());
  const int32_t actions[3] = {4, 0, 2};
  for (int t = 0; t < 60; ++t) {
    a.Step(actions, oa.data(), na.data(), ra.data(), ta.data(), ua.data(), &ea);
    b.Step(actions, ob.data(), nb.data(), rb.data(), tb.data(), ub.data(), &eb);
    ASSERT_EQ(oa, ob);
    ASSERT_EQ(na, nb);
  }
  ASSERT_EQ(ea.size(), eb.size());
  EXPECT_GT(ea.size(), 3u);
  EXPECT_EQ(ea[0].outcome, "goal");  // env 0 always moves right
}

TEST(DownsamplePath, KeepsEndpointsAndBound) {
  std::vector<float> path;
  for (int i = 0; i < 100; ++i) path.insert(path.end(), {float(i), 0.f, 1.f});
  const auto d = DownsamplePath(path, 10);
  ASSERT_EQ(d.size(), 30u);
  EXPECT_EQ(d[0], 0.f);
  EXPECT_EQ(d[27], 99.f);
  EXPECT_EQ(DownsamplePath(path, 200), path);
}

// The rate counts from a mark one to two periods old: a status a few milliseconds after the one
// before it (a retried write) reports the recent rate, and a whole period without a step shows 0.
TEST(StepRate, CountsFromAMarkOneToTwoPeriodsOld) {
  using Clock = StepRate::Clock;
  const Clock::time_point t0{};
  const auto at = [&](double s) {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  StepRate rate(0.25, t0);
  EXPECT_DOUBLE_EQ(rate.At(at(0.25), 1000), 4000.0);       // 1000 steps in 0.25 s
  EXPECT_DOUBLE_EQ(rate.At(at(0.26), 1000), 1000 / 0.26);  // 10 ms on, no step: counted from 0
  EXPECT_DOUBLE_EQ(rate.At(at(0.50), 2000), 4000.0);       // counted from the mark at 0.25
  EXPECT_DOUBLE_EQ(rate.At(at(0.60), 2000), 1000 / 0.35);  // still from the mark at 0.25
  EXPECT_DOUBLE_EQ(rate.At(at(0.75), 2000), 0.0);          // from 0.50: a period without a step
  EXPECT_DOUBLE_EQ(rate.At(at(1.00), 3000), 4000.0);       // going again
}

TEST(InProcTransport, WorkersAndLearnerExchangeEverythingExactly) {
  TransportOptions t;
  t.inbox_batches = 8;  // small, so that back-pressure really happens
  InProcHub hub("run-1", TransitionSpec{14, 5, 64}, t);
  auto learner = hub.MakeLearner();
  testing::ExpectExchangeIsExact({"run-1", 3, 4000, 4, 10}, *learner, [&] { return hub.MakeWorker(); });
  ASSERT_TRUE(hub.latest_metrics());
  EXPECT_EQ(hub.latest_metrics()->run_id, "run-1");
}

TEST(InProcTransport, WorkerIgnoresWeightsOfAnotherRun) {
  TransportOptions t;
  InProcHub hub("run-1", TransitionSpec{14, 5, 64}, t);
  auto learner = hub.MakeLearner();
  auto worker = hub.MakeWorker();
  WeightsMessage w;
  w.run_id = "run-2";
  w.version = 3;
  learner->PublishWeights(w);
  WeightsMessage got;
  EXPECT_FALSE(worker->PollWeights(0, &got));
  EXPECT_EQ(worker->foreign_weights(), 1u);
  w.run_id = "run-1";
  w.version = 4;
  learner->PublishWeights(w);
  EXPECT_TRUE(worker->PollWeights(0, &got));
  EXPECT_EQ(got.version, 4u);
  EXPECT_FALSE(worker->PollWeights(4, &got));  // nothing newer
}

// A transport whose transitions writer times out `refusals` times in a row (a learner behind),
// recording the statuses published meanwhile.
class BackPressuredTransport final : public WorkerTransport {
 public:
  explicit BackPressuredTransport(int refusals) : refusals_(refusals) {}
  bool PublishTransitions(const TransitionBatch&) override {
    if (refusals_ > 0) {
      --refusals_;
      ++refused;
      statuses_at_refusal.push_back(statuses);
      return false;
    }
    ++accepted;
    return true;
  }
  bool PublishSegment(const RolloutSegment&) override { return true; }
  bool PublishEpisode(const EpisodeSummaryMessage&) override { return true; }
  bool PublishStatus(const WorkerStatusMessage&) override {
    ++statuses;
    return true;
  }
  bool PollWeights(uint64_t, WeightsMessage*) override { return false; }
  uint64_t foreign_weights() const override { return 0; }
  bool LearnerConnected() override { return true; }

  int refused = 0, accepted = 0, statuses = 0;
  std::vector<int> statuses_at_refusal;

 private:
  int refusals_;
};

TEST(WorkerLoop, HeartbeatsWhileHeldBackByTheLearner) {
  BackPressuredTransport transport(5);
  DummyEnvOptions eo;
  eo.num_envs = 4;
  DummyEnv env(eo);
  WorkerLoopOptions o;
  o.run_id = "run-1";
  o.act_randomly = true;
  o.heartbeat_s = 1000;  // no periodic heartbeat within this test: only the retries beat
  o.max_env_steps = 64;  // exactly one batch of 64 transitions
  std::atomic<bool> stop{false};
  const WorkerLoopStats s = RunWorkerLoop(o, env, nullptr, transport, stop);
  EXPECT_EQ(s.publish_retries, 5u);
  EXPECT_EQ(s.publish_failures, 0u);
  EXPECT_EQ(transport.accepted, 1);
  // One status before the loop, then one after each refused write: the learner keeps seeing
  // the worker alive however long the back-pressure lasts.
  ASSERT_EQ(transport.statuses_at_refusal.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(transport.statuses_at_refusal[i], 1 + i);
}

}  // namespace
}  // namespace wingman::transport
