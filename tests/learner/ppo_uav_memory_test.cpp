// Memory on the UAV task (labels integration, slow: about 2 x (10 s + 1-2 min) on one free core,
// several minutes on a loaded machine): on the `thesis` observation (eq. 6.1, the goal-relative
// position only, the master is invisible) a recurrent PPO beats a feed-forward PPO with the same
// budget, averaged over two seeds.
#include <gtest/gtest.h>

#include "tests/learner/ppo_uav_fixture.h"

namespace wingman::app {
namespace {

using testing::SmallSetConfig;
using testing::TrainAndEvaluate;

// The `thesis` observation (eq. 6.1) shows only the goal-relative position: the master is
// invisible, so a policy can only dodge it by remembering where in the episode it is.
TEST(UavOnPolicyLearning, RecurrentPpoBeatsFeedForwardOnTheThesisObservation) {
  double ff_sum = 0, rnn_sum = 0;
  for (uint64_t seed : {1, 2}) {
    AppConfig config = SmallSetConfig("ppo", "thesis");
    config.seed = seed;
    config.train.budget = 1000000;
    config.train.envs = 64;         // 64 sequences of 32 steps per update: BPTT over 32 steps,
    config.ppo.rollout_steps = 32;  // mini-batches of 16 whole sequences
    config.ppo.learning_rate = 1e-3;
    config.ppo.anneal_lr = false;   // as measured (0.70 lstm against 0.45 feed-forward)
    const double ff = TrainAndEvaluate(config).after.success_rate();
    config.ppo.network.memory = "lstm";
    const double rnn = TrainAndEvaluate(config).after.success_rate();
    std::printf("thesis observation, seed %llu: feed-forward %.3f, lstm %.3f\n",
                static_cast<unsigned long long>(seed), ff, rnn);
    ff_sum += ff;
    rnn_sum += rnn;
  }
  EXPECT_GT(rnn_sum / 2, ff_sum / 2 + 0.15);
}

}  // namespace
}  // namespace wingman::app
