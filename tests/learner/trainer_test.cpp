// The in-process trainer on the tiny corridor MDP (chain_env.h): each algorithm learns to walk to
// the goal from held-out starts; the run is reproducible under a seed; metrics and hooks fire.
#include <gtest/gtest.h>

#include "learner/trainer.h"
#include "tests/learner/chain_env.h"

namespace wingman::learner {
namespace {

DqnTrainConfig ChainConfig(const std::string& algo) {
  DqnTrainConfig c;
  c.train.algo = algo;
  c.train.budget = 30000;
  c.train.envs = 8;
  c.train.replay_ratio = 0.25;
  c.train.learning_starts = 500;
  c.train.metrics_every = 500;
  c.replay.capacity = 20000;
  c.dqn.gamma = 0.95;
  c.dqn.tau = 0.01;
  // The settings the corridor tests were measured with (before the UAV-tuned defaults).
  c.dqn.reward_scale = 1.0;
  c.dqn.learning_rate = 1e-3;
  c.replay.n_step = 1;
  c.network.preset = "thesis";
  c.exploration.epsilon_decay = 0.01;
  return c;
}

EvalResult TrainAndEvaluate(const DqnTrainConfig& c, uint64_t seed, int* metric_lines = nullptr) {
  testing::ChainEnv env(c.train.envs, 12, /*held_out=*/false, seed);
  TrainHooks hooks;
  int lines = 0;
  hooks.metrics = [&](const nlohmann::json& j) {
    ++lines;
    // common/run_record.h: the counters at the top, the trainer's numbers under "train".
    EXPECT_EQ(j.value("type", ""), "learner");
    EXPECT_TRUE(j.contains("env_steps") && j.contains("updates") && j.contains("updates_per_s") &&
                j.contains("train_success_rate"));
    const nlohmann::json& t = j.at("train");
    EXPECT_TRUE(t.contains("loss") && t.contains("q_taken") && t.contains("td_abs") &&
                t.contains("grad_norm") && t.contains("epsilon") && t.contains("target"));
  };
  TrainResult r = Train(c, env, nullptr, seed, hooks);
  if (metric_lines) *metric_lines = lines;
  EXPECT_GE(r.progress.env_steps, c.train.budget);
  EXPECT_GT(r.progress.updates, 0);
  testing::ChainEnv held_out(10, 12, /*held_out=*/true, seed + 100);
  GreedyQPolicy greedy(r.learner->online());
  return Evaluate(greedy, held_out, 200);
}

TEST(Trainer, DoubleDqnLearnsTheCorridorFromHeldOutStarts) {
  int lines = 0;
  const EvalResult r = TrainAndEvaluate(ChainConfig("ddqn"), 1, &lines);
  EXPECT_EQ(r.episodes, 200);
  EXPECT_GE(r.success_rate(), 0.95) << r.ToJson().dump();
  EXPECT_GT(lines, 5);
}

TEST(Trainer, DqnLearnsTheCorridor) {
  EXPECT_GE(TrainAndEvaluate(ChainConfig("dqn"), 2).success_rate(), 0.95);
}

TEST(Trainer, DuelingLearnsTheCorridor) {
  EXPECT_GE(TrainAndEvaluate(ChainConfig("dueling"), 3).success_rate(), 0.95);
}

TEST(Trainer, PrioritizedNStepApexLearnsTheCorridor) {
  DqnTrainConfig c = ChainConfig("ddqn");
  c.replay.prioritized = true;
  c.replay.n_step = 3;
  c.exploration.schedule = "apex";
  EXPECT_GE(TrainAndEvaluate(c, 4).success_rate(), 0.95);
}

TEST(Trainer, UntrainedPolicyDoesNotSolveIt) {
  // The evaluation can fail: a random network rarely reaches the goal from every start.
  DqnTrainConfig c = ChainConfig("ddqn");
  c.train.budget = 8;
  c.train.learning_starts = 1000000;
  testing::ChainEnv env(8, 12, false, 5);
  TrainResult r = Train(c, env, nullptr, 5);
  EXPECT_EQ(r.progress.updates, 0);
  testing::ChainEnv held_out(10, 12, true, 6);
  GreedyQPolicy greedy(r.learner->online());
  EXPECT_LT(Evaluate(greedy, held_out, 200).success_rate(), 0.95);
}

TEST(Trainer, SameSeedSameWeights) {
  DqnTrainConfig c = ChainConfig("ddqn");
  c.train.budget = 4000;
  testing::ChainEnv a(8, 12, false, 7), b(8, 12, false, 7);
  TrainResult ra = Train(c, a, nullptr, 7), rb = Train(c, b, nullptr, 7);
  ASSERT_GT(ra.progress.updates, 0);
  EXPECT_EQ(ra.progress.updates, rb.progress.updates);
  EXPECT_TRUE(std::equal(ra.learner->online().parameters().begin(),
                         ra.learner->online().parameters().end(),
                         rb.learner->online().parameters().begin()));
}

// The periodic evaluations (the shared learner::Evaluate with the greedy Q policy) keep the
// results the DQN trainer's own evaluator gave on this run (bit-identical: returns compare
// exactly).
TEST(Trainer, PeriodicEvaluationsKeepTheirPinnedResults) {
  DqnTrainConfig c = ChainConfig("ddqn");
  c.train.eval_every = 5000;
  c.eval.episodes = 50;
  testing::ChainEnv env(8, 12, false, 3), eval(5, 12, true, 9);
  std::vector<EvalResult> evals;
  TrainHooks hooks;
  hooks.evaluated = [&](const EvalResult& r, const TrainProgress&) { evals.push_back(r); };
  Train(c, env, &eval, 3, hooks);
  const std::vector<double> pinned = {0.9256000113487244, 0.928000009059906,  0.9304000067710877,
                                      0.932400004863739,  0.9316000056266784, 0.9248000121116638};
  ASSERT_EQ(evals.size(), pinned.size());
  for (size_t k = 0; k < pinned.size(); ++k) {
    EXPECT_EQ(evals[k].episodes, 50) << k;
    EXPECT_EQ(evals[k].successes, 50) << k;
    EXPECT_EQ(evals[k].mean_return, pinned[k]) << k;
  }
}

}  // namespace
}  // namespace wingman::learner
