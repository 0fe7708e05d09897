// The default scenario set builds for the seeds a comparison uses. With seed 2 the default library
// threw "could not place near-goal conflicts" on 'city:seed=1' before: the generator counted
// failed setups over the whole place (1000 held-out starts need dozens of setups) instead of
// failed setups in a row.
#include <gtest/gtest.h>

#include "planner/scenario_generator.h"

namespace wingman::planner {
namespace {

TEST(DefaultScenarioSet, HeldOutStartsBuildForSeedTwo) {
  const ScenarioOptions o;  // the defaults `wingman compare` and `wingman eval` use
  ScenarioLibrary lib(o, 2);
  const std::vector<Scenario>& held_out = lib.HeldOut();
  EXPECT_EQ(static_cast<int>(held_out.size()), o.held_out);
  int near_goal = 0;
  for (const Scenario& s : held_out) near_goal += s.place == ConflictPlace::kNearGoal;
  EXPECT_GE(near_goal, o.held_out / 3);  // the place that could not be filled before
}

}  // namespace
}  // namespace wingman::planner
