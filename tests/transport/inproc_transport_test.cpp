#include "transport/inproc_transport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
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
  const size_t n = 3 * 14;
  std::vector<EpisodeEnd> ea, eb;
  a.Reset();
  b.Reset();
  const int32_t actions[3] = {4, 0, 2};
  for (int t = 0; t < 60; ++t) {
    a.Step(actions);
    b.Step(actions);
    ASSERT_TRUE(std::equal(a.obs(), a.obs() + n, b.obs()));
    for (int e = 0; e < 3; ++e)
      ASSERT_TRUE(std::equal(a.next_obs(e), a.next_obs(e) + 14, b.next_obs(e)));
    a.TakeEnded(&ea);
    b.TakeEnded(&eb);
  }
  ASSERT_EQ(ea.size(), eb.size());
  EXPECT_GT(ea.size(), 3u);
  EXPECT_STREQ(a.outcome_names()[ea[0].outcome], "goal");  // env 0 always moves right
  // Env 0 reaches the goal (a success), env 1 (moving left) crashes, env 2 (still) times out.
  const char* want[3] = {"goal", "collision_building", "timeout"};
  for (const EpisodeEnd& end : ea) {
    ASSERT_TRUE(end.env >= 0 && end.env < 3);
    EXPECT_STREQ(a.outcome_names()[end.outcome], want[end.env]);
    EXPECT_EQ(end.success, end.env == 0);
  }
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

// A transport that takes every write and keeps the episode summaries.
class SummaryRecordingTransport final : public WorkerTransport {
 public:
  bool PublishTransitions(const TransitionBatch&) override { return true; }
  bool PublishSegment(const RolloutSegment&) override { return true; }
  bool PublishEpisode(const EpisodeSummaryMessage& m) override {
    episodes.push_back(m);
    return true;
  }
  bool PublishStatus(const WorkerStatusMessage&) override { return true; }
  bool PollWeights(uint64_t, WeightsMessage*) override { return false; }
  uint64_t foreign_weights() const override { return 0; }
  bool LearnerConnected() override { return true; }

  std::vector<EpisodeSummaryMessage> episodes;
};

// The summaries name each episode's outcome with the environment's names (the DummyEnv's), and the
// name is the one of how the episode ended: its return is the DummyEnv's reward for that ending.
TEST(WorkerLoop, EpisodeSummariesCarryTheEnvironmentsOutcomeNames) {
  SummaryRecordingTransport transport;
  DummyEnvOptions eo;
  eo.num_envs = 4;
  DummyEnv env(eo);
  WorkerLoopOptions o;
  o.run_id = "run-1";
  o.worker_id = 2;
  o.act_randomly = true;
  o.max_env_steps = 4 * 500;
  std::atomic<bool> stop{false};
  const WorkerLoopStats s = RunWorkerLoop(o, env, nullptr, transport, stop);
  ASSERT_EQ(transport.episodes.size(), s.episodes);
  std::map<std::string, int> seen;
  for (const EpisodeSummaryMessage& m : transport.episodes) {
    ++seen[m.outcome];
    EXPECT_EQ(m.worker_id, 2u);
    EXPECT_EQ(m.scenario, "dummy");
    EXPECT_EQ(m.path.size(), 3u);
    ASSERT_GT(m.length, 0u);
    const float steps_before = 0.01f * static_cast<float>(m.length - 1);
    const float last = m.outcome == "goal"                 ? 1.0f
                       : m.outcome == "collision_building" ? -1.0f
                                                           : -0.01f;
    EXPECT_NEAR(m.episode_return, last - steps_before, 1e-4) << m.outcome;
    if (m.outcome == "timeout") {
      EXPECT_EQ(m.length, static_cast<uint32_t>(eo.max_steps));
    }
  }
  EXPECT_EQ(seen.size(), 3u);  // goal, collision_building and timeout, never "none"
  EXPECT_EQ(seen.count("none"), 0u);
  EXPECT_GT(seen["goal"], 0);
  EXPECT_GT(seen["collision_building"], 0);
}

}  // namespace
}  // namespace wingman::transport
