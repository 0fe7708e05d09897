// Learning tests on the tiny cue task (actor_critic_toy_envs.h), through the same in-process loop
// as `wingman train`: A2C, A3C and PPO learn the visible-cue task, and only a recurrent PPO
// learns the hidden-cue task, where a feed-forward policy is stuck at 50 %.
#include <gtest/gtest.h>

#include <cstdio>

#include "learner/on_policy_trainer.h"
#include "tests/learner/actor_critic_toy_envs.h"

namespace wingman::learner {
namespace {

VecEnvFactory CueFactory(int length, bool visible) {
  return [=](int, int num_envs, uint64_t seed) {
    return std::make_unique<testing::CueEnv>(num_envs, length, visible, seed);
  };
}

OnPolicyConfig CueConfig(const std::string& algo, bool lstm, int64_t budget) {
  OnPolicyConfig c;
  c.algo = algo;
  c.train.envs = 16;
  c.train.budget = budget;
  c.ppo.rollout_steps = 16;
  c.ppo.learning_rate = 2e-3;
  c.a3c.learning_rate = 2e-3;
  // The settings these cue tests were measured with (before the UAV-tuned defaults).
  c.a3c.optimizer = "rmsprop";
  c.a3c.rollout_steps = 5;
  c.a3c.entropy_coef = 0.01;
  c.a3c.anneal_lr = false;
  c.ppo.anneal_lr = false;
  for (nn::ActorCriticOptions* o : {&c.ppo.network, &c.a3c.network}) {
    o->hidden = {32};
    o->memory = lstm ? "lstm" : "none";
    o->lstm_size = 32;
  }
  return c;
}

double TrainAndScore(const OnPolicyConfig& c, int length, bool visible, uint64_t seed,
                     OnPolicyResult* out = nullptr) {
  OnPolicyResult r = TrainOnPolicy(c, CueFactory(length, visible), nullptr, seed);
  testing::CueEnv eval(16, length, visible, seed + 99);
  GreedyActorCriticPolicy greedy(*r.policy, eval.num_envs());
  const EvalResult e = Evaluate(greedy, eval, 400);
  if (out != nullptr) *out = std::move(r);
  return e.success_rate();
}

TEST(OnPolicyLearning, A2cLearnsTheVisibleCue) {
  OnPolicyResult r;
  const double acc = TrainAndScore(CueConfig("a2c", false, 60000), 3, true, 1, &r);
  std::printf("a2c visible cue: %.3f\n", acc);
  EXPECT_GE(acc, 0.95);
  EXPECT_EQ(r.max_lag, 0u);  // A2C: every segment acted with the newest weights
}

TEST(OnPolicyLearning, A3cWithLagLearnsTheVisibleCue) {
  OnPolicyConfig c = CueConfig("a3c", false, 60000);
  c.a3c.actors = 4;
  c.a3c.correction = "vtrace";
  OnPolicyResult r;
  const double acc = TrainAndScore(c, 3, true, 2, &r);
  std::printf("a3c (vtrace) visible cue: %.3f, mean lag %.2f\n", acc, r.mean_lag);
  EXPECT_NEAR(r.mean_lag, 1.5, 1e-9);  // lags 0, 1, 2, 3 in every round
  EXPECT_EQ(r.max_lag, 3u);
  EXPECT_GE(acc, 0.95);
}

TEST(OnPolicyLearning, PpoLearnsTheVisibleCue) {
  OnPolicyResult r;
  const double acc = TrainAndScore(CueConfig("ppo", false, 40000), 3, true, 3, &r);
  std::printf("ppo visible cue: %.3f\n", acc);
  EXPECT_GE(acc, 0.95);
  EXPECT_EQ(r.stale_segments, 0u);
}

TEST(OnPolicyLearning, OnlyRecurrentPpoRemembersAHiddenCue) {
  for (uint64_t seed : {11, 12}) {
    const double ff = TrainAndScore(CueConfig("ppo", false, 60000), 4, false, seed);
    const double rnn = TrainAndScore(CueConfig("ppo", true, 60000), 4, false, seed);
    std::printf("hidden cue, seed %llu: feed-forward %.3f, lstm %.3f\n",
                static_cast<unsigned long long>(seed), ff, rnn);
    EXPECT_LT(ff, 0.62);   // a memoryless policy can only guess
    EXPECT_GE(rnn, 0.95);  // the LSTM carries the cue over 3 steps
  }
}

}  // namespace
}  // namespace wingman::learner
