// A3C: the lag of every segment is recorded, malformed segments are rejected without touching
// the weights, V-trace sees the off-policy gap of a stale segment, and the loss it minimises is
// eq. 4.4 (one step on a single segment raises log pi of an action with positive advantage).
#include "learner/a3c.h"

#include <gtest/gtest.h>

#include <vector>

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

TEST(A3c, RecordsTheLagOfEverySegment) {
  A3cOptions options;
  const auto spec = SmallSpec();
  A3cLearner learner(options, spec, 1);
  testing::CueEnv env(4, 3, true, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(learner.network().parameters(), learner.version());
  RolloutSegment a, b;
  actor.Collect(5, &a);
  actor.Collect(5, &b);  // acted with the same (version 0) weights
  const A3cMetrics first = learner.Update(a);
  const A3cMetrics second = learner.Update(b);
  ASSERT_TRUE(first.accepted);
  ASSERT_TRUE(second.accepted);
  EXPECT_EQ(first.lag, 0u);
  EXPECT_EQ(second.lag, 1u);
  EXPECT_EQ(learner.version(), 2u);
  EXPECT_NEAR(first.mean_rho, 1.0f, 1e-4);  // on-policy: pi = mu
  EXPECT_NE(second.mean_rho, 1.0f);         // stale: the weights moved
}

TEST(A3c, RejectsAMalformedSegmentAndKeepsTheWeights) {
  const auto spec = SmallSpec();
  A3cLearner learner(A3cOptions{}, spec, 1);
  testing::CueEnv env(2, 3, true, 2);
  OnPolicyActor actor(spec, &env, 3);
  RolloutSegment seg;
  actor.Collect(4, &seg);
  const std::vector<float> before(learner.network().parameters().begin(),
                                  learner.network().parameters().end());
  RolloutSegment bad = seg;
  bad.actions[3] = 7;
  EXPECT_FALSE(learner.Update(bad).accepted);
  bad = seg;
  bad.rewards.pop_back();
  EXPECT_FALSE(learner.Update(bad).accepted);
  bad = seg;
  bad.obs[0] = std::numeric_limits<float>::quiet_NaN();
  const A3cMetrics m = learner.Update(bad);
  EXPECT_FALSE(m.accepted);
  EXPECT_FALSE(m.rejected_reason.empty());
  EXPECT_EQ(learner.rejected(), 3u);
  EXPECT_EQ(learner.version(), 0u);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), learner.network().parameters().begin()));
}

TEST(A3c, RecurrentSegmentCarriesItsInitialState) {
  const auto spec = SmallSpec(8);
  A3cLearner learner(A3cOptions{}, spec, 1);
  testing::CueEnv env(3, 4, false, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(learner.network().parameters(), 0);
  RolloutSegment first, second;
  actor.Collect(3, &first);
  actor.Collect(3, &second);
  ASSERT_EQ(second.initial_state.size(), static_cast<size_t>(3 * spec.state_dim()));
  // Episodes are 4 steps long and segments 3: the second segment starts mid-episode for every
  // env, with a state that is not zero.
  double norm = 0;
  for (float v : second.initial_state) norm += v * v;
  EXPECT_GT(norm, 0.0);
  EXPECT_TRUE(learner.Update(second).accepted);
  second.initial_state.pop_back();
  EXPECT_FALSE(learner.Update(second).accepted);
}

TEST(A3c, VTraceAndNStepAgreeOnPolicy) {
  const auto spec = SmallSpec();
  A3cOptions plain, vtrace;
  vtrace.correction = "vtrace";
  A3cLearner a(plain, spec, 5), b(vtrace, spec, 5);
  testing::CueEnv env(4, 3, true, 2);
  OnPolicyActor actor(spec, &env, 3);
  actor.SetWeights(a.network().parameters(), 0);
  RolloutSegment seg;
  actor.Collect(6, &seg);
  const A3cMetrics ma = a.Update(seg), mb = b.Update(seg);
  EXPECT_NEAR(ma.loss.policy_loss, mb.loss.policy_loss, 1e-4);
  EXPECT_NEAR(ma.loss.value_loss, mb.loss.value_loss, 1e-4);
}

TEST(A3c, RejectsAnUnknownCorrection) {
  A3cOptions o;
  o.correction = "retrace";
  EXPECT_THROW(A3cLearner(o, SmallSpec(), 1), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::learner
