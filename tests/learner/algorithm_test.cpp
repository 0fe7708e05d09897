// The DQN family on hand-made batches: the targets of algorithm 4.1 and eq. 4.2, the target
// network updates, rejection of non-finite batches, and the optimisers.
#include <gtest/gtest.h>

#include <cmath>

#include "learner/double_dqn.h"
#include "learner/dqn.h"
#include "learner/exploration.h"
#include "learner/nn/optimizer.h"

namespace wingman::learner {
namespace {

// A linear Q-network (no hidden layer): Q(s, .) = W s + b, so targets can be computed by hand.
// obs_dim 2, 2 actions. Parameters are [W (2x2 column-major); b].
nn::NetworkSpec LinearSpec() { return nn::NetworkSpec{2, 2, {}, nn::Activation::kReLU, nn::Head::kQ}; }

Batch HandMadeBatch() {
  Batch b;
  b.Resize(2, 3);
  // s_j (columns 0..2) and s'_j (columns 3..5).
  b.states << 1, 0, 1, /* s' */ 1, 0, 1,  //
      0, 1, 1, /* s' */ 0, 1, 0;
  b.actions = {0, 1, 0};
  b.rewards << 0.5f, -1.0f, 2.0f;
  b.terminal << 0, 0, 1;  // the third transition ends the episode: no bootstrap
  b.nsteps = {1, 1, 1};
  b.weights.setOnes();
  b.indices = {0, 1, 2};
  return b;
}

void SetLinearNets(QLearner& learner) {
  // Online: Q(s', .) for s' = e1 is W e1 = (1, 2): argmax = action 1.
  //         Q(s', .) for s' = e2 is W e2 = (4, 0): argmax = action 0.
  const std::vector<float> online = {1, 2, 4, 0, 0, 0};
  // Target: Q'(e1, .) = (3, 1), Q'(e2, .) = (-1, 5).
  const std::vector<float> target = {3, 1, -1, 5, 0, 0};
  learner.online().SetParameters(online);
  learner.SetTargetParameters(target);
}

DqnOptions TestOptions() {
  DqnOptions o;
  o.reward_scale = 1.0;  // the hand-made targets below are in raw reward units
  o.gamma = 0.95;
  o.batch_size = 3;
  o.loss = "mse";
  o.max_grad_norm = 0;
  return o;
}

TEST(DoubleDqn, TargetDiffersFromDqnExactlyAsEq42) {
  const Batch batch = HandMadeBatch();
  Dqn dqn(TestOptions(), LinearSpec(), nn::Init::kHe, 1);
  DoubleDqn ddqn(TestOptions(), LinearSpec(), nn::Init::kHe, 1);
  SetLinearNets(dqn);
  SetLinearNets(ddqn);
  ASSERT_TRUE(dqn.Update(batch).accepted);
  ASSERT_TRUE(ddqn.Update(batch).accepted);
  // DQN (algorithm 4.1): y = r + gamma max_a Q'(s', a).
  EXPECT_FLOAT_EQ(dqn.td_target()[0], 0.5f + 0.95f * 3.0f);   // max(3, 1)
  EXPECT_FLOAT_EQ(dqn.td_target()[1], -1.0f + 0.95f * 5.0f);  // max(-1, 5)
  EXPECT_FLOAT_EQ(dqn.td_target()[2], 2.0f);                  // terminal
  // Double DQN (eq. 4.2): y = r + gamma Q'(s', argmax_a Q(s', a)).
  EXPECT_FLOAT_EQ(ddqn.td_target()[0], 0.5f + 0.95f * 1.0f);   // online picks 1, Q'(e1, 1) = 1
  EXPECT_FLOAT_EQ(ddqn.td_target()[1], -1.0f + 0.95f * -1.0f); // online picks 0, Q'(e2, 0) = -1
  EXPECT_FLOAT_EQ(ddqn.td_target()[2], 2.0f);
}

TEST(DoubleDqn, NStepBootstrapUsesGammaToTheN) {
  Batch batch = HandMadeBatch();
  batch.nsteps = {3, 1, 1};
  DoubleDqn ddqn(TestOptions(), LinearSpec(), nn::Init::kHe, 1);
  SetLinearNets(ddqn);
  ASSERT_TRUE(ddqn.Update(batch).accepted);
  EXPECT_FLOAT_EQ(ddqn.td_target()[0], 0.5f + std::pow(0.95f, 3.0f) * 1.0f);
}

TEST(QLearner, SoftTargetUpdateMovesByTau) {
  DqnOptions o = TestOptions();
  o.tau = 0.001;
  DoubleDqn ddqn(o, LinearSpec(), nn::Init::kHe, 1);
  SetLinearNets(ddqn);
  const std::vector<float> target_before(ddqn.target().parameters().begin(),
                                         ddqn.target().parameters().end());
  ASSERT_TRUE(ddqn.Update(HandMadeBatch()).accepted);
  const auto online = ddqn.online().parameters();
  const auto target = ddqn.target().parameters();
  for (size_t k = 0; k < target.size(); ++k) {
    // theta' <- tau theta + (1 - tau) theta'   (after the optimiser step on theta)
    EXPECT_NEAR(target[k], 0.001f * online[k] + 0.999f * target_before[k], 1e-6f) << k;
  }
  // And it did move: theta changed and theta' followed by a thousandth of the gap.
  EXPECT_NE(target[0], target_before[0]);
}

TEST(QLearner, HardTargetUpdateCopiesEveryK) {
  DqnOptions o = TestOptions();
  o.target_update = "hard";
  o.target_update_every = 3;
  Dqn dqn(o, LinearSpec(), nn::Init::kHe, 1);
  SetLinearNets(dqn);
  const std::vector<float> before(dqn.target().parameters().begin(), dqn.target().parameters().end());
  const Batch batch = HandMadeBatch();
  for (int k = 0; k < 2; ++k) ASSERT_TRUE(dqn.Update(batch).accepted);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), dqn.target().parameters().begin()));
  ASSERT_TRUE(dqn.Update(batch).accepted);
  EXPECT_TRUE(std::equal(dqn.online().parameters().begin(), dqn.online().parameters().end(),
                         dqn.target().parameters().begin()));
}

TEST(QLearner, NonFiniteBatchIsRejectedAndWeightsUnchanged) {
  DoubleDqn ddqn(TestOptions(), LinearSpec(), nn::Init::kHe, 1);
  SetLinearNets(ddqn);
  const std::vector<float> before(ddqn.online().parameters().begin(), ddqn.online().parameters().end());
  Batch batch = HandMadeBatch();
  batch.rewards[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(ddqn.Update(batch).accepted);
  batch = HandMadeBatch();
  batch.states(0, 4) = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(ddqn.Update(batch).accepted);
  EXPECT_EQ(ddqn.rejected_batches(), 2u);
  EXPECT_EQ(ddqn.updates(), 0u);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), ddqn.online().parameters().begin()));
  // A finite batch is then accepted.
  EXPECT_TRUE(ddqn.Update(HandMadeBatch()).accepted);
  for (float p : ddqn.online().parameters()) EXPECT_TRUE(std::isfinite(p));
}

TEST(QLearner, HugeRewardsNeverMakeWeightsNonFinite) {
  DqnOptions o = TestOptions();
  o.loss = "mse";
  o.max_grad_norm = 10;
  DoubleDqn ddqn(o, LinearSpec(), nn::Init::kHe, 1);
  Batch batch = HandMadeBatch();
  batch.rewards << 3e38f, -3e38f, 3e38f;  // the squared error overflows to inf
  for (int k = 0; k < 5; ++k) ddqn.Update(batch);
  for (float p : ddqn.online().parameters()) EXPECT_TRUE(std::isfinite(p));
  EXPECT_GT(ddqn.rejected_batches(), 0u);
}

TEST(QLearner, MakeQLearnerNamesAndDuelingHead) {
  nn::NetworkSpec spec{3, 5, {8}, nn::Activation::kReLU, nn::Head::kQ};
  EXPECT_STREQ(MakeQLearner("dqn", DqnOptions{}, spec, nn::Init::kHe, 1)->name(), "dqn");
  EXPECT_STREQ(MakeQLearner("ddqn", DqnOptions{}, spec, nn::Init::kHe, 1)->name(), "ddqn");
  auto dueling = MakeQLearner("dueling", DqnOptions{}, spec, nn::Init::kHe, 1);
  EXPECT_STREQ(dueling->name(), "dueling");
  EXPECT_EQ(dueling->online().spec().head, nn::Head::kDueling);
  EXPECT_THROW(MakeQLearner("sarsa", DqnOptions{}, spec, nn::Init::kHe, 1), std::invalid_argument);
}

TEST(Optimizer, AdamFirstStepIsLearningRateTimesSign) {
  // With bias correction, Adam's first step is lr * g / (|g| + eps) ~ lr * sign(g).
  nn::OptimizerOptions o;
  o.learning_rate = 0.01f;
  nn::Optimizer adam(3, o);
  std::vector<float> p = {1, 1, 1}, g = {0.5f, -2.0f, 1e-3f};
  adam.Step(p, g);
  EXPECT_NEAR(p[0], 0.99f, 1e-6f);
  EXPECT_NEAR(p[1], 1.01f, 1e-6f);
  EXPECT_NEAR(p[2], 0.99f, 1e-5f);
}

TEST(Optimizer, RmspropStep) {
  nn::OptimizerOptions o;
  o.kind = "rmsprop";
  o.learning_rate = 0.01f;
  o.rms_alpha = 0.99f;
  nn::Optimizer rms(1, o);
  std::vector<float> p = {1}, g = {2};
  rms.Step(p, g);  // v = 0.01 * 4 = 0.04, step = 0.01 * 2 / 0.2 = 0.1
  EXPECT_NEAR(p[0], 0.9f, 1e-5f);
  EXPECT_THROW(nn::Optimizer(1, nn::OptimizerOptions{"sgd"}), std::invalid_argument);
}

TEST(Optimizer, ClipGradNorm) {
  std::vector<float> g = {3, 4};
  EXPECT_FLOAT_EQ(nn::ClipGradNorm(g, 1.0f), 5.0f);
  EXPECT_NEAR(g[0], 0.6f, 1e-6f);
  EXPECT_NEAR(g[1], 0.8f, 1e-6f);
  std::vector<float> small = {0.3f, 0.4f};
  EXPECT_FLOAT_EQ(nn::ClipGradNorm(small, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(small[0], 0.3f);
}

TEST(Exploration, EpisodeDecayEq68) {
  EpisodeDecayEpsilon eps(1.0, 0.0055, 0.05);
  eps.OnEpisodeEnd();
  EXPECT_DOUBLE_EQ(eps.value(), 1.0 - 0.0055);
  // eps_min is reached after ceil(log(0.05) / log(1 - beta)) = 544 episodes, and stays.
  int episodes = 1;
  while (eps.value() > 0.05) {
    eps.OnEpisodeEnd();
    ++episodes;
  }
  EXPECT_EQ(episodes, static_cast<int>(std::ceil(std::log(0.05) / std::log(1 - 0.0055))));
  eps.OnEpisodeEnd();
  EXPECT_DOUBLE_EQ(eps.value(), 0.05);
}

TEST(Exploration, ApexPerActorEpsilon) {
  EXPECT_DOUBLE_EQ(ApexEpsilon(0, 8), 0.4);
  EXPECT_NEAR(ApexEpsilon(7, 8), std::pow(0.4, 8.0), 1e-12);
  EXPECT_NEAR(ApexEpsilon(3, 8), std::pow(0.4, 1.0 + 7.0 * 3 / 7), 1e-12);
  EXPECT_DOUBLE_EQ(ApexEpsilon(0, 1), 0.4);
  EXPECT_THROW(ApexEpsilon(8, 8), std::invalid_argument);
}

TEST(Exploration, AgentIsGreedyAtZeroAndRandomAtOne) {
  nn::NetworkSpec spec{2, 2, {}, nn::Activation::kReLU, nn::Head::kQ};
  EpsilonGreedyAgent agent(spec, 3);
  agent.SetParameters(std::vector<float>{1, 2, 4, 0, 0, 0}, 1);  // Q(e1) = (1, 2), Q(e2) = (4, 0)
  Eigen::MatrixXf obs(2, 2);
  obs << 1, 0, 0, 1;
  std::vector<int32_t> actions(2);
  std::vector<float> zero(2, 0.0f), one(2, 1.0f);
  agent.Act(obs, zero, actions);
  EXPECT_EQ(actions, (std::vector<int32_t>{1, 0}));
  int changed = 0;
  for (int k = 0; k < 200; ++k) {
    agent.Act(obs, one, actions);
    changed += (actions[0] != 1) + (actions[1] != 0);
  }
  EXPECT_GT(changed, 150);  // about half of 400 draws pick the other action
  EXPECT_LT(changed, 250);
}

}  // namespace
}  // namespace wingman::learner
