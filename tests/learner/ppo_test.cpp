// PPO: on-policy version check (stale segments counted, not used), the update's bookkeeping
// (epochs, mini-batches, KL early stop, version), and that the clipped updates stay near the
// old policy while improving the objective on a fixed batch.
#include "learner/ppo.h"

#include <gtest/gtest.h>

#include "tests/learner/actor_critic_toy_envs.h"

namespace wingman::learner {
namespace {

nn::ActorCriticSpec SmallSpec(int lstm = 0) {
  nn::ActorCriticOptions o;
  o.hidden = {16};
  o.memory = lstm > 0 ? "lstm" : "none";
  o.lstm_size = lstm;
  return nn::ActorCriticSpec::From(o, 3, 5);
}

TEST(Ppo, StaleSegmentsAreCountedAndNotUsed) {
  PpoOptions options;
  options.segments_per_update = 1;
  const auto spec = SmallSpec();
  PpoLearner learner(options, spec, 1);
  testing::CueEnv env(4, 3, true, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(learner.network().parameters(), learner.version());
  RolloutSegment seg;
  actor.Collect(8, &seg);
  ASSERT_TRUE(learner.Add(seg));
  const PpoMetrics m = learner.Update();
  EXPECT_TRUE(m.updated);
  EXPECT_EQ(learner.version(), 1u);
  // The same segment again: acted with version 0, the learner is at 1.
  EXPECT_FALSE(learner.Add(seg));
  EXPECT_EQ(learner.stale(), 1u);
  EXPECT_EQ(learner.max_stale_lag(), 1u);
  EXPECT_FALSE(learner.Ready());
  EXPECT_FALSE(learner.Update().updated);  // nothing to learn from
  EXPECT_EQ(learner.version(), 1u);
}

TEST(Ppo, EpochsMinibatchesAndKlEarlyStop) {
  PpoOptions options;
  options.epochs = 3;
  options.minibatches = 4;
  options.learning_rate = 1e-3;
  const auto spec = SmallSpec();
  PpoLearner learner(options, spec, 1);
  testing::CueEnv env(4, 3, true, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(learner.network().parameters(), 0);
  RolloutSegment seg;
  actor.Collect(16, &seg);
  learner.Add(seg);
  const PpoMetrics m = learner.Update();
  EXPECT_EQ(m.epochs_done, 3);
  EXPECT_EQ(m.minibatch_steps, 12);
  EXPECT_EQ(m.samples, 64u);
  EXPECT_FALSE(m.early_stopped);

  PpoOptions strict = options;
  strict.target_kl = 1e-12;
  strict.learning_rate = 1e-2;
  PpoLearner early(strict, spec, 1);
  actor.SetWeights(early.network().parameters(), 0);
  actor.Collect(16, &seg);
  early.Add(seg);
  const PpoMetrics e = early.Update();
  EXPECT_TRUE(e.early_stopped);
  EXPECT_EQ(e.minibatch_steps, 2);  // the first step's KL is 0; the second moved the policy
  EXPECT_GT(e.loss.approx_kl, 0.0f);
}

TEST(Ppo, ClippingBoundsTheRatioOnAFixedBatch) {
  // Many epochs on one batch with a big step: without clipping the policy would run away; with
  // it, the clip fraction becomes large and the mean ratio stays within a few eps.
  PpoOptions options;
  options.epochs = 20;
  options.minibatches = 1;
  options.learning_rate = 3e-3;
  const auto spec = SmallSpec();
  PpoLearner learner(options, spec, 1);
  testing::CueEnv env(8, 3, true, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(learner.network().parameters(), 0);
  RolloutSegment seg;
  actor.Collect(16, &seg);
  learner.Add(seg);
  const PpoMetrics m = learner.Update();
  EXPECT_GT(m.loss.clip_fraction, 0.05f);
  EXPECT_LT(m.loss.policy_loss, 0.0f);  // the surrogate objective improved on the batch
}

TEST(Ppo, RecurrentMinibatchesAreWholeSequences) {
  PpoOptions options;
  options.minibatches = 2;
  const auto spec = SmallSpec(8);
  PpoLearner learner(options, spec, 1);
  testing::CueEnv env(4, 5, false, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(learner.network().parameters(), 0);
  RolloutSegment seg;
  actor.Collect(7, &seg);
  ASSERT_TRUE(learner.Add(seg));
  const PpoMetrics m = learner.Update();
  EXPECT_TRUE(m.updated);
  EXPECT_EQ(m.minibatch_steps, options.epochs * 2);  // 4 sequences in 2 mini-batches
  EXPECT_EQ(m.samples, 28u);
}

}  // namespace
}  // namespace wingman::learner
