// The on-policy learning tests (label integration) on the learning-test scenario set
// of the DDQN learning test (ppo_uav_fixture.h: LearningSetConfig): PPO and A2C reach at least 90%
// goal (A2C 85%) on the held-out starts in 2 of 3 seeds (sensing observation).
#include <gtest/gtest.h>

#include "tests/learner/k_of_n.h"
#include "tests/learner/ppo_uav_fixture.h"

namespace wingman::app {
namespace {

using testing::Outcome;
using testing::SmallSetConfig;
using testing::TrainAndEvaluate;

// LearningSetConfig (ppo_uav_fixture.h): one city, 300 training scenarios, 200 held-out starts.
// PPO with its defaults (Adam 5e-4 annealed linearly to 0, 16 envs x 128 steps, 4 epochs of 4
// mini-batches) over 3M steps: seeds 1, 2, 3 reached 0.930, 0.940 and 0.945 held-out goal. The
// test asks 2 of 3 seeds at 0.9.
TEST(UavOnPolicyLearning, PpoReachesNinetyPercentGoalOnHeldOutStarts) {
  const learning_tests::SeedVote vote = learning_tests::KOfNSeeds(2, 3, [](int seed, std::string* figure) {
    AppConfig config = testing::LearningSetConfig("ppo");
    config.seed = seed;
    config.train.budget = 3000000;
    const Outcome o = TrainAndEvaluate(config);
    EXPECT_EQ(o.before.successes, 0);  // the task is not solved untrained
    EXPECT_EQ(o.after.episodes, 200);
    EXPECT_EQ(o.result.stale_segments, 0u);
    *figure = "trained " + std::to_string(o.after.success_rate());
    return o.after.success_rate() >= 0.9;
  });
  EXPECT_TRUE(vote.ok()) << learning_tests::Describe(vote);
}

// A2C (A3C with zero lag) with its defaults (Adam 5e-4 annealed, 32-step segments, entropy
// 0.003) over 5M steps. Seeds 1, 2, 3 reached 0.920, 0.900 and 0.855 held-out goal: A2C is less
// stable than PPO across seeds (docs/performance.md). The test asks 2 of 3 seeds at 0.85.
TEST(UavOnPolicyLearning, A2cReachesEightyFivePercentGoalOnHeldOutStarts) {
  const learning_tests::SeedVote vote = learning_tests::KOfNSeeds(2, 3, [](int seed, std::string* figure) {
    AppConfig config = testing::LearningSetConfig("a2c");
    config.seed = seed;
    config.train.budget = 5000000;
    const Outcome o = TrainAndEvaluate(config);
    EXPECT_EQ(o.after.episodes, 200);
    EXPECT_EQ(o.result.max_lag, 0u);
    *figure = "trained " + std::to_string(o.after.success_rate());
    return o.after.success_rate() >= 0.85;
  });
  EXPECT_TRUE(vote.ok()) << learning_tests::Describe(vote);
}

}  // namespace
}  // namespace wingman::app
