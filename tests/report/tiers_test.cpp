// The test tiers (report/tiers.h) on one small test city: every scenario a tier keeps is
// avoidable (the oracle, which knows the masters' motion, flies all of them to the goal under the
// nominal environment), the avoidability counts add up, and a tier's JSON carries the baselines
// flown on the same episodes.
#include <gtest/gtest.h>

#include "report/tiers.h"
#include "worker/oracle.h"

namespace wingman::report {
namespace {

TierRequest SmallRequest() {
  TierRequest r;
  r.scenarios.test_cities = 1;
  r.episodes = 60;
  r.baselines = {"straight", "avoider", "oracle"};
  return r;
}

TEST(Tiers, KeptScenariosAreAvoidableAndTheOracleFliesThemAll) {
  const TierRequest r = SmallRequest();
  TestCities cache;
  const Tier t3 = BuildTier("T3", r, &cache);
  ASSERT_EQ(t3.parts.size(), 1u);
  const TierPart& part = t3.parts[0];
  ASSERT_EQ(static_cast<int64_t>(part.scenarios.size()), r.episodes);
  EXPECT_GE(part.checked, static_cast<int64_t>(cache.scenarios.size()));
  EXPECT_EQ(part.checked - part.unavoidable, static_cast<int64_t>(cache.scenarios.size()));
  worker::AvoidableSummary again;
  EXPECT_EQ(worker::KeepAvoidable(part.scenarios, part.env, &again).size(), part.scenarios.size());
  EXPECT_EQ(again.rejected, 0);

  const PolicyFactory straight = [](int) { return MakeBaselinePolicy("straight", worker::kLocalObsDim); };
  const nlohmann::json j = EvaluateTier(t3, straight, 16, r.episodes, 5, r.baselines);
  EXPECT_EQ(j["tier"], "T3");
  EXPECT_EQ(j["episodes"], r.episodes);
  EXPECT_DOUBLE_EQ(j["baselines"]["oracle"].get<double>(), 1.0);
  // The policy here is `straight` itself: the same episodes give the same rate.
  EXPECT_DOUBLE_EQ(j["success_rate"].get<double>(), j["baselines"]["straight"].get<double>());
  EXPECT_LT(j["baselines"]["straight"].get<double>(), 0.2);
  EXPECT_GT(j["baselines"]["avoider"].get<double>(), j["baselines"]["straight"].get<double>());
  EXPECT_EQ(j["avoidable_check"]["checked"], part.checked);
}

TEST(Tiers, ThreeMastersPartHasThreeMastersAndIsAvoidable) {
  const TierRequest r = SmallRequest();
  const Tier t5 = BuildTier("T5", r);
  ASSERT_EQ(t5.parts.size(), 2u);
  for (size_t p = 0; p < 2; ++p) {
    const TierPart& part = t5.parts[p];
    EXPECT_EQ(static_cast<int64_t>(part.scenarios.size()), r.episodes) << part.name;
    for (const planner::Scenario& s : part.scenarios) EXPECT_EQ(s.masters.size(), p + 2) << part.name;
    worker::AvoidableSummary again;
    worker::KeepAvoidable(part.scenarios, part.env, &again);
    EXPECT_EQ(again.rejected, 0) << part.name;
  }
}

}  // namespace
}  // namespace wingman::report
