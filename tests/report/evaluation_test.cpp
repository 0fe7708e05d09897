// The one evaluator (learner/evaluation.h) under report/: a checkpoint's greedy policy flown by
// learner::Evaluate on a cycling EnvBatch and by EvaluateScenarios counts the same episodes, and
// the scenario evaluations, the baselines and `wingman play` keep the outcome counts, returns,
// separations and path ratios pinned here, measured on this fixture with the evaluators each had
// before they shared learner::Evaluate (bit-identical: the doubles compare exactly).
#include "learner/evaluation.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>

#include "learner/nn/actor_critic.h"
#include "learner/nn/checkpoint.h"
#include "learner/nn/network.h"
#include "planner/scenario_generator.h"
#include "report/evaluation.h"
#include "report/play.h"
#include "worker/env_batch.h"
#include "worker/prepared_scenario.h"

namespace wingman::report {
namespace {

namespace fs = std::filesystem;
namespace nn = learner::nn;
using worker::Outcome;

// goal, collision_building, collision_master, out_of_map, timeout
using Counts = std::array<uint64_t, 5>;
constexpr std::array<Outcome, 5> kOrder = {Outcome::kGoal, Outcome::kCollisionBuilding,
                                           Outcome::kCollisionMaster, Outcome::kOutOfMap,
                                           Outcome::kTimeout};

Counts CountsOf(const worker::OutcomeCounts& c) {
  Counts out{};
  for (size_t k = 0; k < kOrder.size(); ++k) out[k] = c[kOrder[k]];
  return out;
}

Counts CountsOf(const learner::EvalResult& r) {
  Counts out{};
  for (size_t k = 0; k < kOrder.size(); ++k)
    out[k] = r.outcomes.counts[static_cast<int>(kOrder[k])];
  return out;
}

// 30 held-out starts (10 per conflict place) on the small library's one city, and a Q network
// and a recurrent actor-critic with fixed random weights, saved as checkpoints.
class EvaluationTest : public ::testing::Test {
 protected:
  static constexpr int64_t kEpisodes = 30;
  static constexpr uint64_t kSeed = 11;

  void SetUp() override {
    planner::ScenarioOptions o = planner::ScenarioOptions::Small();
    o.train_per_place = 10;
    o.held_out = 30;
    o.starts_per_setup = 5;
    planner::ScenarioLibrary library(o, 1);
    scenarios_ = library.HeldOut();
    ASSERT_EQ(static_cast<int64_t>(scenarios_.size()), kEpisodes);
    prepared_ = worker::MakeEnvScenarios(scenarios_, env_);
    const int D = prepared_->obs_dim();
    dir_ = fs::temp_directory_path() / ("wingman-evaluation-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    nn::QNetwork q(
        nn::NetworkSpec{D, worker::kNumActions, {16}, nn::Activation::kReLU, nn::Head::kQ});
    q.Initialize(nn::Init::kHe, 3);
    nn::SaveCheckpoint(dir_ / "q.wnet", q, "{}");
    nn::ActorCritic ac(nn::ActorCriticSpec::Parse(
        "ac-v1 in=" + std::to_string(D) + " hidden=16 act=tanh trunk=shared lstm=8 actions=5"));
    ac.Initialize(nn::Init::kOrthogonal, 99);
    nn::SaveCheckpoint(dir_ / "ac.wnet", ac, "{}");
  }
  void TearDown() override { fs::remove_all(dir_); }

  EvalReport Scenarios(learner::ActingPolicy& policy, int envs) {
    return EvaluateScenarios(policy, scenarios_, env_, kEpisodes, envs, kSeed, "fixture");
  }

  std::vector<planner::Scenario> scenarios_;
  worker::EnvOptions env_;
  std::shared_ptr<const worker::EnvScenarios> prepared_;
  fs::path dir_;
};

TEST_F(EvaluationTest, CheckpointsCountTheSameThroughBothPathsAndAsPinned) {
  struct Pinned {
    const char* checkpoint;
    Counts counts;
    double mean_return, min_separation, mean_min_separation;
  };
  const Pinned pinned[] = {
      {"q.wnet", {0, 24, 1, 5, 0}, -95.20809071858724, 1.7512296438217163, 18.635072338581086},
      {"ac.wnet", {0, 13, 13, 4, 0}, -93.75925242106119, 0.8709529042243958, 8.953155376513799},
  };
  for (const Pinned& p : pinned) {
    for (int envs : {7, 30}) {
      SCOPED_TRACE(std::string(p.checkpoint) + ", " + std::to_string(envs) + " envs");
      // The learner's path: any VecEnv, here the scenarios cycled as EvaluateScenarios cycles them.
      worker::EnvBatch batch(prepared_, envs, kSeed, worker::ScenarioOrder::kCycle);
      std::vector<int64_t> seen;
      const learner::EvalResult direct =
          learner::Evaluate(*LoadPolicy(dir_ / p.checkpoint, envs), batch, kEpisodes,
                            [&](const EpisodeEnd&, int64_t i) { seen.push_back(i); });
      EXPECT_EQ(CountsOf(direct), p.counts);
      EXPECT_EQ(direct.mean_return, p.mean_return);
      EXPECT_EQ(direct.min_separation, p.min_separation);
      std::sort(seen.begin(), seen.end());
      for (int64_t i = 0; i < kEpisodes; ++i) EXPECT_EQ(seen.at(i), i);  // each start once
      // report's path: the same episodes, with traces.
      auto policy = LoadPolicy(dir_ / p.checkpoint, envs);
      const EvalReport r = Scenarios(*policy, envs);
      EXPECT_EQ(r.episodes, kEpisodes);
      EXPECT_EQ(CountsOf(r.counts), p.counts);
      EXPECT_EQ(r.mean_return, p.mean_return);
      EXPECT_EQ(r.min_separation, p.min_separation);
      EXPECT_EQ(r.mean_min_separation, p.mean_min_separation);
      EXPECT_EQ(r.path_length_ratio, -1.0);  // no goal
      uint64_t by_place = 0;
      for (const auto& c : r.by_place) by_place += c.episodes();
      EXPECT_EQ(by_place, static_cast<uint64_t>(kEpisodes));
    }
  }
}

TEST_F(EvaluationTest, BaselinesKeepTheirPinnedCounts) {
  struct Pinned {
    const char* baseline;
    int envs;
    Counts counts;
    double mean_return, mean_min_separation, path_length_ratio;
  };
  const Pinned pinned[] = {
      {"straight", 7, {0, 0, 30, 0, 0}, -92.13289260864258, 1.3848443667093913, -1},
      {"straight", 30, {0, 0, 30, 0, 0}, -92.13289260864258, 1.3848443667093913, -1},
      {"avoider", 7, {25, 3, 0, 2, 0}, 127.99925079345704, 5.000402108828227, 1.0257715404557728},
      {"avoider", 30, {25, 3, 0, 2, 0}, 127.99925079345704, 5.000402108828227, 1.025771540455773},
      {"random", 7, {5, 9, 5, 8, 3}, -28.348217900594076, 9.35131292740504, 1.1643011410425201},
      {"random", 30, {7, 8, 5, 8, 2}, -15.142184066772462, 8.54530778725942, 1.1882321993916451},
  };
  for (const Pinned& p : pinned) {
    SCOPED_TRACE(std::string(p.baseline) + ", " + std::to_string(p.envs) + " envs");
    auto policy = MakeBaselinePolicy(p.baseline, prepared_->obs_dim());
    const EvalReport r = Scenarios(*policy, p.envs);
    EXPECT_EQ(CountsOf(r.counts), p.counts);
    EXPECT_EQ(r.mean_return, p.mean_return);
    EXPECT_EQ(r.mean_min_separation, p.mean_min_separation);
    EXPECT_EQ(r.path_length_ratio, p.path_length_ratio);
  }
}

TEST_F(EvaluationTest, PlayKeepsItsPinnedEpisodes) {
  struct Pinned {
    std::string policy;
    Counts counts;
    double total_return, total_length;
  };
  const Pinned pinned[] = {
      {"straight", {0, 0, 12, 0, 0}, -1155.0224533081055, 179},
      {"avoider", {9, 3, 0, 0, 0}, 1257.4385070800781, 511},
      {"random", {1, 1, 6, 4, 0}, -838.510498046875, 350},
      {(dir_ / "q.wnet").string(), {0, 7, 0, 5, 0}, -1150.6172714233398, 180},
  };
  for (const Pinned& p : pinned) {
    SCOPED_TRACE(p.policy);
    auto policy = MakePlayPolicy(p.policy, prepared_->obs_dim());
    std::vector<int> order;
    const PlayOutcome o =
        FlyEpisodes(prepared_, 5, *policy, 12, [&](int i, const worker::EpisodeRecord& ep) {
          order.push_back(i);
          EXPECT_EQ(ep.scenario_index, static_cast<size_t>(i) % scenarios_.size());
          EXPECT_EQ(ep.scenario, (*prepared_)[ep.scenario_index].name);
        });
    EXPECT_EQ(CountsOf(o.counts), p.counts);
    EXPECT_EQ(o.total_return, p.total_return);
    EXPECT_EQ(o.total_length, p.total_length);
    ASSERT_EQ(o.episodes.size(), 12u);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(order.at(i), i);  // one env: the episodes in order
  }
}

}  // namespace
}  // namespace wingman::report
