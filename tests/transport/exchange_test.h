// The exchange every transport must get exactly right, one test body run over the in-process
// transport (inproc_transport_test.cpp) and over DDS (dds_transport_test.cpp): W worker loops on
// the DummyEnv and one learner service. Every env step arrives once; nothing is lost, rejected or
// foreign; every worker loads the learner's weights; the replay ratio and the weight versions
// hold; the learner's metrics records go out.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tests/transport/test_doubles.h"
#include "tests/transport/wait_for.h"
#include "transport/dummy_env.h"
#include "transport/learner_service.h"
#include "transport/worker_loop.h"

namespace wingman::transport::testing {

// Passes everything through to a worker transport, except that once `hold_after` transitions went
// out and no weights came back yet, PollWeights waits (bounded by WaitFor, heartbeating with the
// worker's last status) until weights arrive. A worker loop with a step budget then cannot finish
// before it loaded weights from the learner, however slowly the learner gets to broadcasting them.
class HoldUntilWeights final : public WorkerTransport {
 public:
  HoldUntilWeights(WorkerTransport& inner, uint64_t hold_after)
      : inner_(inner), hold_after_(hold_after) {}
  bool PublishTransitions(const TransitionBatch& batch) override {
    if (!inner_.PublishTransitions(batch)) return false;
    sent_ += batch.count;
    return true;
  }
  bool PublishSegment(const RolloutSegment& segment) override {
    return inner_.PublishSegment(segment);
  }
  bool PublishEpisode(const EpisodeSummaryMessage& episode) override {
    return inner_.PublishEpisode(episode);
  }
  bool PublishStatus(const WorkerStatusMessage& status) override {
    last_status_ = status;
    return inner_.PublishStatus(status);
  }
  bool PollWeights(uint64_t have_version, WeightsMessage* out) override {
    using namespace std::chrono_literals;
    if (inner_.PollWeights(have_version, out)) return got_weights_ = true;
    if (got_weights_ || sent_ < hold_after_) return false;
    auto last_beat = std::chrono::steady_clock::now();
    got_weights_ = WaitFor([&] {
      if (std::chrono::steady_clock::now() - last_beat > 100ms) {  // not lost while held
        inner_.PublishStatus(last_status_);
        last_beat = std::chrono::steady_clock::now();
      }
      return inner_.PollWeights(have_version, out);
    });
    return got_weights_;
  }
  uint64_t foreign_weights() const override { return inner_.foreign_weights(); }
  bool LearnerConnected() override { return inner_.LearnerConnected(); }

 private:
  WorkerTransport& inner_;
  const uint64_t hold_after_;
  uint64_t sent_ = 0;
  bool got_weights_ = false;
  WorkerStatusMessage last_status_;
};

// The env steps of worker `id`'s latest status the learner heard (0 when it heard none).
inline uint64_t HeardSteps(LearnerTransport& learner, int id) {
  for (const auto& w : learner.inbox().Workers()) {
    if (w.worker_id == static_cast<uint32_t>(id)) return w.status.env_steps;
  }
  return 0;
}

struct Exchange {
  std::string run_id;
  int workers = 2;
  uint64_t steps_per_worker = 4000;
  int envs_per_worker = 4;
  uint64_t weights_every = 10;  // learner updates between two weight broadcasts
};

// Runs the exchange over `learner` and workers from `make_worker` and checks it.
inline void ExpectExchangeIsExact(
    const Exchange& x, LearnerTransport& learner,
    const std::function<std::unique_ptr<WorkerTransport>()>& make_worker) {
  const uint64_t total = x.workers * x.steps_per_worker;
  std::atomic<bool> stop{false};
  std::vector<WorkerLoopStats> stats(x.workers);
  std::vector<std::unique_ptr<CheckingPolicy>> policies;
  std::vector<std::thread> threads;
  for (int w = 0; w < x.workers; ++w) {
    policies.push_back(std::make_unique<CheckingPolicy>(5));
    threads.emplace_back([&, w] {
      auto transport = make_worker();
      DummyEnvOptions eo;
      eo.num_envs = x.envs_per_worker;
      eo.seed = 7 * w;
      DummyEnv env(eo);
      WorkerLoopOptions o;
      o.worker_id = w;
      o.incarnation = 1;
      o.run_id = x.run_id;
      o.max_env_steps = x.steps_per_worker;
      o.epsilon = {0.5f};
      o.seed = w;
      // Wait until the learner is there, so that nothing is published into the void.
      WeightsMessage first;
      ASSERT_TRUE(WaitFor([&] { return transport->PollWeights(0, &first); }));
      // Halfway through its budget the worker waits for weights newer than the first: the learner
      // broadcasts them only after it trained on enough transitions, which a busy machine can
      // delay until after a worker sent its last ones.
      HoldUntilWeights held(*transport, x.steps_per_worker / 2);
      stats[w] = RunWorkerLoop(o, env, policies[w].get(), held, stop);
      // Stay until the learner got everything, the worker's last status included (DDS:
      // RELIABLE delivery needs the writer).
      WaitFor([&] { return learner.inbox().Stats().transitions >= total; });
      WaitFor([&] { return HeardSteps(learner, w) >= x.steps_per_worker; });
    });
  }
  CountingTrainer trainer;
  LearnerServiceOptions lo;
  lo.run_id = x.run_id;
  lo.weights_every = x.weights_every;
  lo.replay_ratio = 0.05;
  lo.max_env_steps = total;
  lo.metrics_period_s = 0.01;
  lo.max_seconds = 60;  // a bound against hanging
  int records = 0;
  const auto r = RunLearnerService(
      lo, &trainer, learner, nullptr,
      [&](const nlohmann::json& j) { records += j["type"] == "learner"; }, stop);
  for (auto& th : threads) th.join();

  EXPECT_EQ(r.stop_reason, "budget");
  EXPECT_EQ(r.env_steps, total);
  EXPECT_EQ(trainer.transitions, total);
  EXPECT_EQ(trainer.max_action, 4);
  // The replay ratio holds: floor(0.05 * env steps) updates (the last pass may stop short).
  EXPECT_LE(r.updates, static_cast<uint64_t>(0.05 * r.env_steps));
  EXPECT_GE(r.updates + 64, static_cast<uint64_t>(0.05 * r.env_steps));
  EXPECT_EQ(r.version, 2 + r.updates / x.weights_every);  // initial + every weights_every + final
  uint64_t episodes = 0;
  for (int w = 0; w < x.workers; ++w) {
    EXPECT_EQ(stats[w].env_steps, x.steps_per_worker);
    EXPECT_EQ(stats[w].publish_failures, 0u);
    EXPECT_GT(stats[w].policy_version, 0u);
    EXPECT_GT(policies[w]->loads.load(), 0);
    episodes += stats[w].episodes;
  }
  EXPECT_TRUE(WaitFor([&] { return learner.inbox().Stats().episodes == episodes; }));
  const InboxStats s = learner.inbox().Stats();
  EXPECT_EQ(s.lost_batches, 0u);
  EXPECT_EQ(s.rejected_total, 0u);
  EXPECT_EQ(s.foreign_run, 0u);
  EXPECT_EQ(s.transitions, total);
  EXPECT_GT(records, 0);
  const auto workers = learner.inbox().Workers();
  ASSERT_EQ(workers.size(), static_cast<size_t>(x.workers));
  for (const auto& w : workers) {
    EXPECT_EQ(w.transitions, x.steps_per_worker);
    // The last status a worker sends, after its last batch, counts all its env steps.
    EXPECT_EQ(w.status.env_steps, x.steps_per_worker);
  }
}

}  // namespace wingman::transport::testing
