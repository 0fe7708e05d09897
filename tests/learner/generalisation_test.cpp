// Generalisation, end to end: `wingman train --algo ddqn` with the defaults (a stream of fresh
// training cities, the local observation, the training variation) and a short budget, then the
// test tier T3 on unseen cities that training never saw (three test cities here), flown by the
// policy and the straight baseline on the same episodes (report/tiers.h). Statistics over seeds:
// at least 2 of 3 seeds reach kGoal (k_of_n.h: the third runs only when the first two disagree),
// and every seed run beats `straight` by far, so that one unlucky seed does not fail the suite
// while a policy that memorises or does not learn does.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "tests/learner/k_of_n.h"

namespace {

namespace fs = std::filesystem;

constexpr double kGoal = 0.80;     // T3 success of a seed (3 test cities, 900 episodes)
constexpr int kSeeds = 3, kNeeded = 2;

nlohmann::json TrainAndTest(const fs::path& dir, int seed) {
  const std::string cmd = std::string(WINGMAN_BINARY) + " train --algo ddqn --budget 600000" +
                          " --set seed=" + std::to_string(seed) + " --set run.dir=" + dir.string() +
                          " --set run.name=s" + std::to_string(seed) +
                          " --set eval.tiers=[T3] --set scenarios.test_cities=3 --set eval.episodes=900"
                          " > " + (dir / ("s" + std::to_string(seed) + ".log")).string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd;
  std::ifstream in(dir / ("s" + std::to_string(seed)) / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  EXPECT_TRUE(summary.is_object() && summary.contains("test_tiers")) << "no test_tiers in seed " << seed;
  return summary.is_object() && summary.contains("test_tiers") ? summary["test_tiers"].at(0) : nlohmann::json();
}

TEST(Generalisation, DoubleDqnOnTheStreamFliesUnseenCities) {
  const fs::path dir = fs::temp_directory_path() / ("wingman-generalisation-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  const auto vote = wingman::learning_tests::KOfNSeeds(kNeeded, kSeeds, [&](int seed, std::string* figure) {
    const nlohmann::json t3 = TrainAndTest(dir, seed);
    if (!t3.is_object()) return false;
    EXPECT_EQ(t3["tier"], "T3");
    EXPECT_GE(t3["episodes"].get<int64_t>(), 800);
    const double success = t3["success_rate"].get<double>();
    const double straight = t3["baselines"]["straight"].get<double>();
    char text[160];
    std::snprintf(text, sizeof text, "T3 success %.3f [%.3f, %.3f], straight %.3f, avoider %.3f", success,
                  t3["ci95"][0].get<double>(), t3["ci95"][1].get<double>(), straight,
                  t3["baselines"]["avoider"].get<double>());
    *figure = text;
    EXPECT_GT(success, straight + 0.5) << "seed " << seed;
    return success >= kGoal;
  });
  EXPECT_TRUE(vote.ok()) << wingman::learning_tests::Describe(vote);
  fs::remove_all(dir);
}

}  // namespace
