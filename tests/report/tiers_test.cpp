// The test tiers (report/tiers.h) on one small test city: every scenario a tier keeps is
// avoidable (the oracle, which knows the masters' motion, flies all of them to the goal under the
// nominal environment), the avoidability counts add up, and a tier's JSON carries the baselines
// flown on the same episodes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "report/set_cache.h"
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

// A fresh folder under the system's temporary directory, removed at the end of the test.
struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("wingman-set-cache-" + std::to_string(::getpid()) + "-" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { std::filesystem::remove_all(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

bool SameScenarios(const std::vector<planner::Scenario>& a, const std::vector<planner::Scenario>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].map_id != b[i].map_id || a[i].start != b[i].start || a[i].goal != b[i].goal ||
        a[i].masters.size() != b[i].masters.size() || a[i].slave_path.size() != b[i].slave_path.size() ||
        a[i].conflict_arclength != b[i].conflict_arclength) {
      return false;
    }
  }
  return true;
}

TEST(SetCache, ASecondBuildReadsTheSameSetAndAnotherKeyOrADamagedFilePlansAgain) {
  TempDir dir;
  TierRequest r = SmallRequest();
  r.episodes = 30;
  r.set_cache = dir.path;
  const Tier planned = BuildTier("T3", r);
  const Tier read = BuildTier("T3", r);
  ASSERT_EQ(planned.parts.size(), 1u);
  ASSERT_EQ(read.parts.size(), 1u);
  EXPECT_TRUE(SameScenarios(planned.parts[0].scenarios, read.parts[0].scenarios));
  EXPECT_EQ(planned.parts[0].checked, read.parts[0].checked);
  EXPECT_EQ(planned.parts[0].unavoidable, read.parts[0].unavoidable);
  // The same episodes: a policy reads the same rate on both.
  const PolicyFactory avoider = [](int) { return MakeBaselinePolicy("avoider", worker::kLocalObsDim); };
  EXPECT_EQ(EvaluateTier(planned, avoider, 8, r.episodes, 5, {})["success_rate"],
            EvaluateTier(read, avoider, 8, r.episodes, 5, {})["success_rate"]);

  SetCache cache(dir.path);
  int made = 0;
  const auto make = [&] {
    ++made;
    CachedSet c;
    c.scenarios = planned.parts[0].scenarios;
    c.checked = 7;
    return c;
  };
  EXPECT_EQ(cache.Get("key a", make).checked, 7);
  EXPECT_EQ(cache.Get("key a", make).checked, 7);
  EXPECT_EQ(made, 1);
  cache.Get("key b", make);  // another key: planned
  EXPECT_EQ(made, 2);
  // Damage every stored scenario file: the next read fails its checks and plans again.
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
    if (e.path().extension() != ".wsc") continue;
    std::filesystem::resize_file(e.path(), std::filesystem::file_size(e.path()) / 2);
  }
  const CachedSet again = cache.Get("key a", make);
  EXPECT_EQ(made, 3);
  EXPECT_EQ(cache.stats().read_errors, 1);
  EXPECT_TRUE(SameScenarios(again.scenarios, planned.parts[0].scenarios));
  EXPECT_EQ(cache.stats().hits, 1);
}

TEST(SetCache, AnEditedMapFileChangesItsKey) {
  TempDir dir;
  std::filesystem::create_directories(dir.path);
  const std::filesystem::path file = dir.path / "map.yaml";
  std::ofstream(file) << "a";
  const std::string before = MapKey("boxes:" + file.string());
  std::ofstream(file, std::ios::app) << "bc";
  EXPECT_NE(MapKey("boxes:" + file.string()), before);
  EXPECT_EQ(MapKey("city:seed=3"), "city:seed=3");
}

}  // namespace
}  // namespace wingman::report
