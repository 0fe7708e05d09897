#include "dashboard/prometheus.h"

#include <gtest/gtest.h>

#include <cmath>

#include "prometheus_parse.h"

namespace wingman::dashboard {
namespace {

using testing::ParsePrometheusText;
using testing::PromValue;

TEST(Prometheus, FormatsValuesAndEscapesLabels) {
  EXPECT_EQ(FormatValue(1.5), "1.5");
  EXPECT_EQ(FormatValue(0.1), "0.1");
  EXPECT_EQ(FormatValue(std::nan("")), "NaN");
  EXPECT_EQ(FormatValue(INFINITY), "+Inf");
  EXPECT_EQ(FormatValue(-INFINITY), "-Inf");
  EXPECT_EQ(EscapeLabelValue("a\"b\\c\nd"), "a\\\"b\\\\c\\nd");
  EXPECT_EQ(SanitizeMetricName("q/mean-1"), "q_mean_1");
  EXPECT_EQ(SanitizeMetricName("1x"), "_x");
  EXPECT_TRUE(IsValidMetricName("wingman_a:b_1"));
  EXPECT_FALSE(IsValidMetricName("1a"));
}

TEST(Prometheus, WriterOutputParsesBackExactly) {
  PrometheusWriter w;
  w.Family("wingman_test_total", "counter", "A help text with a \\ and\na newline");
  w.Sample({{"run", "a \"quoted\" run"}, {"worker", "3"}}, 42);
  w.Sample({{"run", "b"}, {"worker", "3"}}, 0.125);
  w.Family("wingman_nan", "gauge", "not a number");
  w.Sample({}, std::nan(""));
  const auto families = ParsePrometheusText(w.text());
  ASSERT_EQ(families.size(), 2u);
  EXPECT_EQ(families.at("wingman_test_total").type, "counter");
  EXPECT_EQ(PromValue(families, "wingman_test_total", {{"run", "a \"quoted\" run"}, {"worker", "3"}}),
            42);
  EXPECT_EQ(PromValue(families, "wingman_test_total", {{"run", "b"}, {"worker", "3"}}), 0.125);
  EXPECT_TRUE(std::isnan(PromValue(families, "wingman_nan", {})));
  EXPECT_THROW(w.Family("bad name", "gauge", ""), std::invalid_argument);
  EXPECT_THROW(w.Family("ok", "histogram", ""), std::invalid_argument);
}

TEST(Prometheus, TheStrictParserRejectsBrokenText) {
  // The parser must be able to fail, or "parses back" would prove nothing.
  EXPECT_THROW(ParsePrometheusText("x 1\n"), std::runtime_error);  // no TYPE
  EXPECT_THROW(ParsePrometheusText("# TYPE x gauge\nx{a=\"1} 1\n"), std::runtime_error);
  EXPECT_THROW(ParsePrometheusText("# TYPE x gauge\nx 1\n# TYPE y gauge\ny 1\nx 2\n"),
               std::runtime_error);  // family split
  EXPECT_THROW(ParsePrometheusText("# TYPE x gauge\nx 1\nx 2\n"), std::runtime_error);
  EXPECT_THROW(ParsePrometheusText("# TYPE x gauge\nx one\n"), std::runtime_error);
}

TEST(Prometheus, RunsRenderAsWingmanFamiliesWithRunAndWorkerLabels) {
  ModelOptions o;
  o.window = 10;
  std::map<std::string, RunModel> runs;
  runs.emplace("alpha", RunModel("alpha", o));
  runs.emplace("beta", RunModel("beta", o));
  auto& a = runs.at("alpha");
  EpisodeSummaryMessage e;
  e.run_id = "alpha";
  e.outcome = "goal";
  e.episode_return = 2;
  a.OnEpisode(e, 0);
  e.outcome = "collision_master";
  e.episode_return = 4;
  a.OnEpisode(e, 0);
  LearnerMetricsMessage lm;
  lm.run_id = "alpha";
  lm.version = 9;
  lm.env_steps = 1234;
  lm.names = {"loss", "q/mean", "worker.1.lost_batches"};
  lm.values = {0.75, 3.5, 2};
  a.OnLearnerMetrics(lm);
  WorkerStatusMessage s;
  s.run_id = "alpha";
  s.worker_id = 1;
  s.pid = 77;
  s.policy_version = 8;
  s.env_steps = 1000;
  s.env_steps_per_s = 512;
  a.OnWorkerStatus(s, /*now=*/50.0);
  a.UpdateLiveness(60.0);  // silent for 10 s: lost

  const auto families = ParsePrometheusText(RenderRuns(runs, 60.0));
  EXPECT_EQ(PromValue(families, "wingman_dashboard_runs", {}), 2);
  EXPECT_EQ(PromValue(families, "wingman_episodes_total", {{"run", "alpha"}}), 2);
  EXPECT_EQ(PromValue(families, "wingman_episodes_total", {{"run", "beta"}}), 0);
  EXPECT_EQ(PromValue(families, "wingman_episode_outcomes_total",
                      {{"run", "alpha"}, {"outcome", "collision_master"}}),
            1);
  EXPECT_EQ(PromValue(families, "wingman_episode_return_mean", {{"run", "alpha"}}), 3);
  EXPECT_EQ(PromValue(families, "wingman_outcome_rate", {{"run", "alpha"}, {"outcome", "goal"}}),
            0.5);
  EXPECT_EQ(PromValue(families, "wingman_learner_loss", {{"run", "alpha"}}), 0.75);
  EXPECT_EQ(PromValue(families, "wingman_learner_q_mean", {{"run", "alpha"}}), 3.5);
  EXPECT_EQ(PromValue(families, "wingman_learner_version", {{"run", "alpha"}}), 9);
  const std::map<std::string, std::string> w1 = {{"run", "alpha"}, {"worker", "1"}};
  EXPECT_EQ(PromValue(families, "wingman_worker_up", w1), 0);
  EXPECT_EQ(PromValue(families, "wingman_worker_heartbeat_age_seconds", w1), 10);
  EXPECT_EQ(PromValue(families, "wingman_worker_env_steps_per_second", w1), 512);
  EXPECT_EQ(PromValue(families, "wingman_worker_policy_lag", w1), 1);
  EXPECT_EQ(PromValue(families, "wingman_worker_samples_lost_total", w1), 2);
  EXPECT_EQ(families.at("wingman_worker_env_steps_total").type, "counter");
  for (const auto& [name, family] : families) EXPECT_EQ(name.rfind("wingman_", 0), 0u) << name;
}

}  // namespace
}  // namespace wingman::dashboard
