// The one evaluator (learner/evaluation.h) on the toy MDPs: the counting rule (env e of E plays
// its first ceil((episodes - e) / E) episodes, numbered e + k E for the observer), the greedy
// policies of both families, and the on-policy trainer's periodic evaluations, whose results are
// pinned here as the per-family evaluators produced them before they shared Evaluate
// (bit-identical: the returns compare exactly; the DQN trainer's are pinned in trainer_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "learner/evaluation.h"
#include "learner/on_policy_trainer.h"
#include "tests/learner/actor_critic_toy_envs.h"
#include "tests/learner/chain_env.h"

namespace wingman::learner {
namespace {

// A policy that counts what the evaluator tells it: always action 0.
class CountingPolicy final : public ActingPolicy {
 public:
  CountingPolicy(int obs_dim, int num_actions) : obs_dim_(obs_dim), num_actions_(num_actions) {}
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return num_actions_; }
  std::string architecture() const override { return "counting"; }
  void Act(const float*, int num_envs, int32_t* actions) override {
    std::fill(actions, actions + num_envs, 0);
    ++steps;
  }
  void EndEpisode(int) override { ++episode_ends; }
  void Bind(VecEnv&) override { ++binds; }
  int64_t steps = 0, episode_ends = 0, binds = 0;

 private:
  int obs_dim_, num_actions_;
};

TEST(Evaluate, EnvEPlaysItsShareAndTheObserverSeesEachEpisodeOnce) {
  for (int E : {1, 7, 64}) {
    SCOPED_TRACE(E);
    testing::ChainEnv env(E, 12, true, 8);
    CountingPolicy policy(env.obs_dim(), env.num_actions());
    std::vector<int64_t> per_env(E, 0), numbers;
    const EvalResult r = Evaluate(policy, env, 50, [&](const EpisodeEnd& end, int64_t i) {
      EXPECT_EQ(i % E, end.env);             // env e's episodes are e, e + E, ...
      EXPECT_EQ(i / E, per_env[end.env]++);  // ... in the order it plays them
      numbers.push_back(i);
    });
    EXPECT_EQ(r.episodes, 50);
    for (int e = 0; e < E; ++e) EXPECT_EQ(per_env[e], e < 50 ? (50 - e + E - 1) / E : 0) << e;
    std::sort(numbers.begin(), numbers.end());
    for (int64_t i = 0; i < 50; ++i) EXPECT_EQ(numbers.at(i), i);
    EXPECT_EQ(policy.binds, 1);
    EXPECT_GE(policy.episode_ends, E + 50);  // every env begins one, and every end is told
  }
  CountingPolicy wrong(3, 3);
  testing::ChainEnv env(4, 12, true, 8);
  EXPECT_THROW(Evaluate(wrong, env, 10), std::invalid_argument);
  CountingPolicy right(env.obs_dim(), env.num_actions());
  EXPECT_THROW(Evaluate(right, env, 0), std::invalid_argument);
}

TEST(Evaluate, EachEnvPlaysItsShareAndJsonHasTheKeys) {
  nn::QNetwork net(nn::NetworkSpec{2, 3, {8}, nn::Activation::kReLU, nn::Head::kQ});
  net.Initialize(nn::Init::kHe, 1);
  testing::ChainEnv env(7, 12, true, 8);
  GreedyQPolicy greedy(net);
  const EvalResult r = Evaluate(greedy, env, 50);
  EXPECT_EQ(r.episodes, 50);
  EXPECT_EQ(r.outcomes.counts[testing::ChainEnv::kTimeout], 50);
  EXPECT_EQ(r.mean_return, -0.3999998867511749);  // pinned: as the DQN family's evaluator gave it
  // The outcome counts are the environment's, under its names.
  ASSERT_EQ(r.outcomes.counts.size(), env.outcome_names().size());
  EXPECT_EQ(r.outcomes.counts[testing::ChainEnv::kNone], 0);
  int64_t total = 0;
  for (size_t k = 1; k < r.outcomes.counts.size(); ++k) total += r.outcomes.counts[k];
  EXPECT_EQ(total, 50);
  EXPECT_EQ(r.successes, r.outcomes.counts[testing::ChainEnv::kGoal]);
  EXPECT_DOUBLE_EQ(r.success_rate(), r.successes / 50.0);
  const nlohmann::json j = r.ToJson();
  for (const char* key :
       {"episodes", "goal", "fell_off", "timeout", "success_rate", "mean_return"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["fell_off"], r.outcomes.counts[testing::ChainEnv::kFellOff]);
  EXPECT_FALSE(j.contains("none"));
  EXPECT_FALSE(j.contains("collision_building"));  // no UAV names in the learner
  nn::QNetwork wrong(nn::NetworkSpec{3, 3, {8}, nn::Activation::kReLU, nn::Head::kQ});
  GreedyQPolicy wrong_greedy(wrong);
  EXPECT_THROW(Evaluate(wrong_greedy, env, 10), std::invalid_argument);
}

TEST(Evaluate, GreedyActorCriticKeepsItsPinnedResultAndItsSize) {
  nn::ActorCritic ac(
      nn::ActorCriticSpec::Parse("ac-v1 in=3 hidden=8 act=tanh trunk=shared lstm=4 actions=5"));
  ac.Initialize(nn::Init::kOrthogonal, 5);
  testing::CueEnv cue(5, 3, false, 4);
  GreedyActorCriticPolicy greedy(ac, cue.num_envs());
  const EvalResult ra = Evaluate(greedy, cue, 37);
  EXPECT_EQ(ra.episodes, 37);
  EXPECT_EQ(ra.successes, 0);
  EXPECT_EQ(ra.mean_return, -1.0);
  // The recurrent state is sized for its environments.
  testing::CueEnv other(6, 3, false, 4);
  EXPECT_THROW(Evaluate(greedy, other, 10), std::invalid_argument);
}

TEST(Evaluate, OnPolicyPeriodicEvaluationsKeepTheirPinnedResults) {
  for (const char* algo : {"ppo", "a2c"}) {
    SCOPED_TRACE(algo);
    OnPolicyConfig c;
    c.algo = algo;
    c.train.envs = 16;
    c.train.budget = 8000;
    c.train.eval_every = 2000;
    c.eval.episodes = 64;
    c.ppo.rollout_steps = 16;
    for (nn::ActorCriticOptions* o : {&c.ppo.network, &c.a3c.network}) {
      o->hidden = {16};
      o->memory = "lstm";
      o->lstm_size = 8;
    }
    testing::CueEnv eval(6, 3, false, 5);
    std::vector<EvalResult> evals;
    OnPolicyHooks hooks;
    hooks.evaluated = [&](const EvalResult& r, const TrainProgress&) { evals.push_back(r); };
    TrainOnPolicy(
        c,
        [](int, int n, uint64_t seed) {
          return std::make_unique<testing::CueEnv>(n, 3, false, seed);
        },
        &eval, 2, hooks);
    const std::vector<int64_t> right = {36, 39, 37, 34};
    const std::vector<double> mean_return = {0.125, 0.21875, 0.15625, 0.0625};
    ASSERT_EQ(evals.size(), right.size());
    for (size_t k = 0; k < right.size(); ++k) {
      EXPECT_EQ(evals[k].episodes, 64) << k;
      EXPECT_EQ(evals[k].successes, right[k]) << k;
      EXPECT_EQ(evals[k].mean_return, mean_return[k]) << k;
    }
  }
}

}  // namespace
}  // namespace wingman::learner
