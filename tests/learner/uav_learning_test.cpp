// The learning test (label integration): Double DQN trained in one process on the fixed
// learning-test scenario set of the UAV avoidance environment (the planner's scenarios, the
// worker's EnvBatch, the learner's trainer: the same pieces as `wingman train`) reaches at least
// 90% goal on the set's held-out starts, which it never trained on, in 2 of 3 seeds.
#include <gtest/gtest.h>

#include <cstdio>

#include "learner/train_config.h"
#include "worker/training_scenarios.h"
#include "tests/learner/k_of_n.h"
#include "tests/learner/ppo_uav_fixture.h"

namespace wingman::app {
namespace {

// LearningSetConfig (ppo_uav_fixture.h): one city, 300 training scenarios, 200 held-out starts on
// the same setups. Everything else is Wingman's default config: the `wingman` network (128, 128
// ReLU), table 4.1 (gamma 0.95, batch 32, soft target tau 0.001 every update), eq. 6.8 epsilon
// decay, rewards scaled by 0.01 in the target, 3-step returns, Adam 3e-4; sensing observation,
// dynamic master. Seeds 1, 2, 3 reached 0.975, 0.990 and 1.000 held-out goal at 600k steps; the
// test asks 2 of 3 seeds at 0.9. A seed is `wingman train --budget 600000 --set seed=S
// --set scenarios.held_out=200 --set scenarios.held_out_maps=[] --set eval.episodes=200`.
TEST(UavLearning, DoubleDqnReachesNinetyPercentGoalOnHeldOutStarts) {
  const learning_tests::SeedVote vote = learning_tests::KOfNSeeds(2, 3, [](int seed, std::string* figure) {
    AppConfig config = testing::LearningSetConfig("ddqn");
    config.seed = seed;
    config.train.budget = 600000;
    planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
    auto train_set = worker::MakeScenarioSet(library, config, "train");
    auto held_out = worker::MakeScenarioSet(library, config, "held_out");
    worker::EnvBatch env(train_set, config.train.envs, config.seed, worker::ScenarioOrder::kRandom);
    worker::EnvBatch eval_env(held_out, config.eval.envs, config.seed + 1000003,
                              worker::ScenarioOrder::kCycle);
    worker::EnvBatch eval_untrained(held_out, config.eval.envs, config.seed + 1000003,
                                    worker::ScenarioOrder::kCycle);

    // Before training: the untrained network does not solve it (the test can fail).
    learner::nn::QNetwork untrained(
        learner::nn::NetworkSpec::From(config.network, env.obs_dim(), env.num_actions()));
    untrained.Initialize(learner::nn::Init::kHe, 99);
    learner::GreedyQPolicy untrained_greedy(untrained);
    const learner::EvalResult before =
        learner::Evaluate(untrained_greedy, eval_untrained, config.eval.episodes);

    learner::TrainResult result =
        learner::Train(learner::DqnTrainConfigOf(config), env, &eval_env, config.seed);
    learner::GreedyQPolicy trained_greedy(result.learner->online());
    const learner::EvalResult after =
        learner::Evaluate(trained_greedy, eval_env, config.eval.episodes);
    std::printf("untrained: %s\ntrained (%ld steps, %ld updates, %.1f s): %s\n",
                before.ToJson().dump().c_str(), static_cast<long>(result.progress.env_steps),
                static_cast<long>(result.progress.updates), result.progress.wall_s,
                after.ToJson().dump().c_str());
    EXPECT_LT(before.success_rate(), 0.5) << before.ToJson().dump();
    EXPECT_EQ(after.episodes, config.eval.episodes);
    EXPECT_EQ(result.learner->rejected_batches(), 0u);
    *figure = "untrained " + std::to_string(before.success_rate()) + ", trained " +
              std::to_string(after.success_rate());
    return after.success_rate() >= 0.9;
  });
  EXPECT_TRUE(vote.ok()) << learning_tests::Describe(vote);
}

}  // namespace
}  // namespace wingman::app
