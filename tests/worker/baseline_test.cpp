// The task is neither trivial nor impossible: on the planner's held-out set, flying the
// global path without avoiding (`straight`) collides with the master in most conflict scenarios,
// and the scripted avoider reaches the goal in most. Label: integration.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <tuple>

#include "planner/scenario_generator.h"
#include "worker/baselines.h"

namespace wingman::worker {
namespace {

struct Rates {
  double goal = 0, collision_master = 0, collision_building = 0, out_of_map = 0, timeout = 0;
};

// Flies every scenario of the set once with the baseline.
Rates Fly(const std::shared_ptr<const EnvScenarios>& set, Baseline baseline) {
  UavEnv env(set, 1, 0);
  std::vector<float> obs(env.obs_dim());
  OutcomeCounts counts;
  for (size_t i = 0; i < set->size(); ++i) {
    env.ResetTo(i, obs.data());
    StepResult r;
    while (r.outcome == Outcome::kNone) {
      const int a = baseline == Baseline::kStraight ? StraightAction() : AvoiderAction(env);
      r = env.Step(a, obs.data());
    }
    counts.Add(r.outcome);
  }
  const double n = static_cast<double>(set->size());
  return {counts[Outcome::kGoal] / n, counts[Outcome::kCollisionMaster] / n,
          counts[Outcome::kCollisionBuilding] / n, counts[Outcome::kOutOfMap] / n,
          counts[Outcome::kTimeout] / n};
}

void Print(const char* what, const char* mode, const Rates& r) {
  std::printf(
      "%-9s %-8s goal %.3f  collision_master %.3f  collision_building %.3f  "
      "out_of_map %.3f  timeout %.3f\n",
      what, mode, r.goal, r.collision_master, r.collision_building, r.out_of_map, r.timeout);
}

class HeldOut : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = new planner::ScenarioLibrary(planner::ScenarioOptions{}, 1);
  }
  static void TearDownTestSuite() { delete library_; }
  static planner::ScenarioLibrary* library_;
};
planner::ScenarioLibrary* HeldOut::library_ = nullptr;

TEST_F(HeldOut, StraightCollidesAndTheAvoiderReachesTheGoal) {
  const std::vector<planner::Scenario>& held_out = library_->HeldOut();
  ASSERT_GE(held_out.size(), 100u);
  for (const char* mode : {"dynamic", "path"}) {
    EnvOptions o;
    o.collision = mode;
    auto set = MakeEnvScenarios(held_out, o);
    const Rates straight = Fly(set, Baseline::kStraight);
    const Rates avoider = Fly(set, Baseline::kAvoider);
    Print("straight", mode, straight);
    Print("avoider", mode, avoider);
    EXPECT_GT(straight.collision_master, 0.5) << mode;
    EXPECT_GT(avoider.goal, 0.5) << mode;
  }
}

TEST_F(HeldOut, HeldOutStartsNeverOverlapTrainingStarts) {
  std::set<std::tuple<std::string, long, long, long>> train;
  for (const auto& s : library_->Train()) {
    train.insert(
        {s.map_id, std::lround(s.start.x()), std::lround(s.start.y()), std::lround(s.start.z())});
  }
  ASSERT_FALSE(train.empty());
  for (const auto& s : library_->HeldOut()) {
    EXPECT_EQ(train.count({s.map_id, std::lround(s.start.x()), std::lround(s.start.y()),
                           std::lround(s.start.z())}),
              0u)
        << s.map_id << " start " << s.start.transpose();
  }
  std::set<std::string> train_maps;
  for (const auto& s : library_->Train()) train_maps.insert(s.map_id);
  for (const auto& s : library_->HeldOutMaps()) EXPECT_EQ(train_maps.count(s.map_id), 0u);
}

}  // namespace
}  // namespace wingman::worker
