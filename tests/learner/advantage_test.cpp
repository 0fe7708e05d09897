// GAE, n-step returns and V-trace against sequences worked out by hand (values in the comments),
// and the on-policy identity V-trace = n-step returns.
#include "learner/advantage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace wingman::learner {
namespace {

// Two envs, T = 3, gamma 0.9, [T, E] layout (index t * 2 + e).
//   env 0: r = 1, 2, 3; V = 0.5, 1.0, 1.5; V(s_3) = 2; terminal after step 1.
//   env 1: r = 0, 1, 0; V = 1, 1, 1;       V(s_3) = 0.5; truncated after step 0, V(cut) = 4.
struct HandSegment {
  std::vector<float> rewards = {1, 0, 2, 1, 3, 0};
  std::vector<float> values = {0.5f, 1, 1, 1, 1.5f, 1};
  std::vector<float> bootstrap = {2.0f, 0.5f};
  std::vector<uint8_t> terminal = {0, 0, 1, 0, 0, 0};
  std::vector<uint8_t> truncated = {0, 1, 0, 0, 0, 0};
  std::vector<float> cut = {0, 4.0f, 0, 0, 0, 0};
  SegmentView View(bool with_cut) const {
    return {3,         2,
            rewards,   values,
            bootstrap, terminal,
            truncated, with_cut ? std::span<const float>(cut) : std::span<const float>()};
  }
};

TEST(Gae, HandComputedSequence) {
  HandSegment h;
  std::vector<float> ret(6), adv(6);
  Gae(h.View(true), 0.9f, 0.8f, ret, adv);
  // env 0: delta_2 = 3 + 0.9 * 2 - 1.5 = 3.3;  A_2 = 3.3
  //        delta_1 = 2 + 0 - 1 = 1 (terminal);  A_1 = 1
  //        delta_0 = 1 + 0.9 * 1 - 0.5 = 1.4;  A_0 = 1.4 + 0.9 * 0.8 * 1 = 2.12
  EXPECT_NEAR(adv[4], 3.3f, 1e-5);
  EXPECT_NEAR(adv[2], 1.0f, 1e-5);
  EXPECT_NEAR(adv[0], 2.12f, 1e-5);
  EXPECT_NEAR(ret[0], 2.62f, 1e-5);
  // env 1: delta_2 = 0.45 - 1 = -0.55;  A_1 = 1 + 0.9 - 1 + 0.72 * -0.55 = 0.504
  //        A_0 = 0 + 0.9 * 4 - 1 = 2.6 (cut: bootstrap from V(cut), no carry)
  EXPECT_NEAR(adv[5], -0.55f, 1e-5);
  EXPECT_NEAR(adv[3], 0.504f, 1e-5);
  EXPECT_NEAR(adv[1], 2.6f, 1e-5);
  // Without a value for the cut, it is treated as terminal: A_0 = 0 - 1.
  Gae(h.View(false), 0.9f, 0.8f, ret, adv);
  EXPECT_NEAR(adv[1], -1.0f, 1e-5);
}

TEST(Gae, LambdaOneIsNStepReturnsAndLambdaZeroIsTd) {
  HandSegment h;
  std::vector<float> ret(6), adv(6), nret(6), nadv(6);
  Gae(h.View(true), 0.9f, 1.0f, ret, adv);
  NStepReturns(h.View(true), 0.9f, nret, nadv);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(ret[i], nret[i], 1e-5) << i;
  // n-step by hand, env 0: R_2 = 3 + 0.9 * 2 = 4.8, R_1 = 2, R_0 = 1 + 0.9 * 2 = 2.8
  EXPECT_NEAR(nret[4], 4.8f, 1e-5);
  EXPECT_NEAR(nret[2], 2.0f, 1e-5);
  EXPECT_NEAR(nret[0], 2.8f, 1e-5);
  EXPECT_NEAR(nadv[0], 2.3f, 1e-5);
  Gae(h.View(true), 0.9f, 0.0f, ret, adv);
  EXPECT_NEAR(adv[0], 1.4f, 1e-5);  // one-step TD error
}

TEST(VTrace, HandComputedValues) {
  // T = 2, E = 1, gamma 0.9: r = 1, 2; V = 0.5, 1.0; V(s_2) = 2; pi/mu = 2, 0.5.
  const std::vector<float> r = {1, 2}, v = {0.5f, 1.0f}, boot = {2.0f};
  const std::vector<uint8_t> none = {0, 0};
  const std::vector<float> log_rho = {std::log(2.0f), std::log(0.5f)};
  SegmentView s{2, 1, r, v, boot, none, none, {}};
  std::vector<float> vs(2), adv(2);
  VTrace(s, log_rho, 0.9f, VTraceOptions{}, vs, adv);
  // t = 1: rho = c = 0.5: delta = 0.5 (2 + 1.8 - 1) = 1.4;  v_1 = 1 + 1.4 = 2.4;  A_1 = 1.4
  // t = 0: rho = c = 1:   delta = 1 + 0.9 - 0.5 = 1.4;  v_0 = 0.5 + 1.4 + 0.9 (2.4 - 1) = 3.16
  //        A_0 = 1 + 0.9 * 2.4 - 0.5 = 2.66
  EXPECT_NEAR(vs[1], 2.4f, 1e-5);
  EXPECT_NEAR(adv[1], 1.4f, 1e-5);
  EXPECT_NEAR(vs[0], 3.16f, 1e-5);
  EXPECT_NEAR(adv[0], 2.66f, 1e-5);
  // rho_bar = 2 lets t = 0 keep its weight 2: A_0 = 2 (1 + 0.9 * 2.4 - 0.5) = 5.32.
  VTraceOptions wide;
  wide.rho_bar = 2.0f;
  VTrace(s, log_rho, 0.9f, wide, vs, adv);
  EXPECT_NEAR(adv[0], 5.32f, 1e-5);
}

TEST(VTrace, OnPolicyEqualsNStepReturns) {
  HandSegment h;
  std::vector<float> vs(6), adv(6), ret(6), nadv(6);
  const std::vector<float> zero(6, 0.0f);
  VTrace(h.View(true), zero, 0.9f, VTraceOptions{}, vs, adv);
  NStepReturns(h.View(true), 0.9f, ret, nadv);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(vs[i], ret[i], 1e-5) << i;
    // A_t = r_t + gamma v_{t+1} - V(s_t) = R_t - V(s_t) on-policy
    EXPECT_NEAR(adv[i], nadv[i], 1e-5) << i;
  }
}

TEST(Advantage, RejectsMismatchedSizes) {
  HandSegment h;
  h.rewards.pop_back();
  std::vector<float> ret(6), adv(6);
  EXPECT_THROW(Gae(h.View(false), 0.9f, 0.9f, ret, adv), std::invalid_argument);
}

TEST(ExplainedVariance, PerfectConstantAndWorse) {
  const std::vector<float> r = {1, 2, 3, 4};
  EXPECT_NEAR(ExplainedVariance(r, r), 1.0f, 1e-6);
  const std::vector<float> c = {2.5f, 2.5f, 2.5f, 2.5f};
  EXPECT_NEAR(ExplainedVariance(c, r), 0.0f, 1e-6);
  const std::vector<float> bad = {4, 3, 2, 1};
  EXPECT_LT(ExplainedVariance(bad, r), 0.0f);
}

}  // namespace
}  // namespace wingman::learner
