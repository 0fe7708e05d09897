// The seed vote of the learning tests (k_of_n.h): it runs seeds in order and stops once decided.
#include "tests/learner/k_of_n.h"

#include <gtest/gtest.h>

#include <vector>

namespace wingman::learning_tests {
namespace {

// Runs the vote over trials whose outcomes are `passes` (by seed 1, 2, ...); the seeds it ran.
std::vector<int> Vote(int k, int n, const std::vector<bool>& passes, SeedVote* out) {
  std::vector<int> ran;
  *out = KOfNSeeds(k, n, [&](int seed, std::string* figure) {
    ran.push_back(seed);
    *figure = "x";
    return static_cast<bool>(passes.at(seed - 1));
  });
  return ran;
}

TEST(KOfNSeeds, StopsOnceKPassed) {
  SeedVote v;
  EXPECT_EQ(Vote(2, 3, {true, true, true}, &v), (std::vector<int>{1, 2}));
  EXPECT_TRUE(v.ok());
  EXPECT_EQ(v.passed, 2);
  EXPECT_EQ(v.ran, 2);
  EXPECT_EQ(v.figures, "seed 1: x pass; seed 2: x pass");
}

TEST(KOfNSeeds, RunsTheLastSeedOnlyWhenItDecides) {
  SeedVote v;
  EXPECT_EQ(Vote(2, 3, {true, false, true}, &v), (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(v.ok());
  EXPECT_EQ(Vote(2, 3, {false, true, false}, &v), (std::vector<int>{1, 2, 3}));
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.passed, 1);
}

TEST(KOfNSeeds, StopsOnceKCanNoLongerPass) {
  SeedVote v;
  EXPECT_EQ(Vote(2, 3, {false, false, true}, &v), (std::vector<int>{1, 2}));
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(Vote(3, 3, {true, false, true}, &v), (std::vector<int>{1, 2}));
  EXPECT_FALSE(v.ok());
  EXPECT_NE(Describe(v).find("1 of 2 seeds run passed, 3 of 3 needed"), std::string::npos)
      << Describe(v);
}

TEST(KOfNSeeds, EveryOutcomeOfThreeSeedsIsDecidedAsTheCountSays) {
  for (int mask = 0; mask < 8; ++mask) {
    const std::vector<bool> passes = {(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0};
    for (int k = 1; k <= 3; ++k) {
      SeedVote v;
      const std::vector<int> ran = Vote(k, 3, passes, &v);
      const int total = passes[0] + passes[1] + passes[2];
      EXPECT_EQ(v.ok(), total >= k) << "mask " << mask << " k " << k;
      // It ran seeds 1, 2, ... up to the first at which the count decides the vote.
      int decided_at = 0, passed = 0;
      while (passed < k && passed + (3 - decided_at) >= k) passed += passes[decided_at++];
      std::vector<int> expected;
      for (int seed = 1; seed <= decided_at; ++seed) expected.push_back(seed);
      EXPECT_EQ(ran, expected) << "mask " << mask << " k " << k;
    }
  }
}

}  // namespace
}  // namespace wingman::learning_tests
