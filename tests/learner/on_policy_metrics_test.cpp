// learner/on_policy_metrics.h: the means of one metrics row, by name and in order.
#include "learner/on_policy_metrics.h"

#include <gtest/gtest.h>

#include <map>

namespace wingman::learner {
namespace {

std::map<std::string, double> AsMap(const std::vector<std::pair<std::string, double>>& v) {
  return {v.begin(), v.end()};
}

A3cMetrics A3cUpdate(float policy_loss, float clip, uint64_t lag, float rho) {
  A3cMetrics m;
  m.accepted = true;
  m.loss.policy_loss = policy_loss;
  m.loss.value_loss = 2 * policy_loss;
  m.loss.entropy = 0.5f;
  m.loss.approx_kl = 0.25f;
  m.loss.clip_fraction = clip;
  m.explained_variance = 0.75f;
  m.grad_norm = 4;
  m.lag = lag;
  m.mean_rho = rho;
  return m;
}

TEST(OnPolicyMetricsWindow, EmptyWindowIsAllZero) {
  const OnPolicyMetricsWindow w;
  EXPECT_EQ(w.updates(), 0);
  EXPECT_EQ(w.mean_rho(), 0.0);
  for (const auto& [name, value] : w.Means(true)) EXPECT_EQ(value, 0.0) << name;
}

TEST(OnPolicyMetricsWindow, NamesInOrderWithAndWithoutClipFraction) {
  OnPolicyMetricsWindow w;
  w.Add(A3cUpdate(1, 0, 0, 1));
  std::vector<std::string> names;
  for (const auto& kv : w.Means(true)) names.push_back(kv.first);
  EXPECT_EQ(names, (std::vector<std::string>{"policy_loss", "value_loss", "entropy", "approx_kl",
                                             "clip_fraction", "explained_variance", "grad_norm",
                                             "lag"}));
  names.clear();
  for (const auto& kv : w.Means(false)) names.push_back(kv.first);
  EXPECT_EQ(names, (std::vector<std::string>{"policy_loss", "value_loss", "entropy", "approx_kl",
                                             "explained_variance", "grad_norm", "lag"}));
}

TEST(OnPolicyMetricsWindow, A3cMeansAndRho) {
  OnPolicyMetricsWindow w;
  w.Add(A3cUpdate(1, 0.1f, 2, 0.5f));
  w.Add(A3cUpdate(3, 0.3f, 4, 1.5f));
  EXPECT_EQ(w.updates(), 2);
  const auto m = AsMap(w.Means(true));
  EXPECT_DOUBLE_EQ(m.at("policy_loss"), 2.0);
  EXPECT_DOUBLE_EQ(m.at("value_loss"), 4.0);
  EXPECT_DOUBLE_EQ(m.at("entropy"), 0.5);
  EXPECT_DOUBLE_EQ(m.at("approx_kl"), 0.25);
  EXPECT_NEAR(m.at("clip_fraction"), 0.2, 1e-7);
  EXPECT_DOUBLE_EQ(m.at("explained_variance"), 0.75);
  EXPECT_DOUBLE_EQ(m.at("grad_norm"), 4.0);
  EXPECT_DOUBLE_EQ(m.at("lag"), 3.0);
  EXPECT_DOUBLE_EQ(w.mean_rho(), 1.0);
}

TEST(OnPolicyMetricsWindow, PpoHasNoLagAndNoRho) {
  OnPolicyMetricsWindow w;
  PpoMetrics p;
  p.loss.policy_loss = 6;
  p.loss.clip_fraction = 0.5f;
  w.Add(p);
  w.Add(A3cUpdate(0, 0, 6, 2));
  const auto m = AsMap(w.Means(true));
  EXPECT_DOUBLE_EQ(m.at("policy_loss"), 3.0);
  EXPECT_DOUBLE_EQ(m.at("clip_fraction"), 0.25);
  EXPECT_DOUBLE_EQ(m.at("lag"), 3.0);      // (0 + 6) / 2
  EXPECT_DOUBLE_EQ(w.mean_rho(), 1.0);     // (0 + 2) / 2
}

TEST(OnPolicyMetricsWindow, ClearStartsANewRow) {
  OnPolicyMetricsWindow w;
  w.Add(A3cUpdate(5, 0, 1, 1));
  w.Clear();
  EXPECT_EQ(w.updates(), 0);
  w.Add(A3cUpdate(1, 0, 0, 1));
  EXPECT_DOUBLE_EQ(AsMap(w.Means(false)).at("policy_loss"), 1.0);
}

}  // namespace
}  // namespace wingman::learner
