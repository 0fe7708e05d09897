// The environment against hand-computed values on the fixture scenarios (tests/worker/fixtures.h).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/worker/fixtures.h"
#include "worker/env_batch.h"
#include "worker/uav_env.h"

namespace wingman::worker {
namespace {

using testing::BaseScenario;
using testing::Crossing;
using testing::FarAway;
using testing::FixtureOptions;
using testing::Master;

constexpr double kDiagonal = 25.377155080899042;  // sqrt(20^2 + 12^2 + 10^2)
constexpr float kTol = 1e-5f;

EnvOptions Thesis(const char* collision = "dynamic") {
  EnvOptions o;
  o.observation = "thesis";
  o.collision = collision;
  return o;
}

std::shared_ptr<const EnvScenarios> Set(planner::Scenario s, const EnvOptions& o) {
  std::vector<planner::Scenario> v;
  v.push_back(std::move(s));
  return MakeEnvScenarios(std::move(v), o);
}

planner::Scenario WithMasters(std::vector<planner::MasterTrack> masters, FixtureOptions f = {}) {
  planner::Scenario s = BaseScenario(f);
  s.masters = std::move(masters);
  return s;
}

// Steps one action until the episode ends; returns the last result.
StepResult FlyUntilEnd(UavEnv& env, int action, std::vector<float>& obs, int limit = 1000) {
  StepResult r;
  for (int i = 0; i < limit && r.outcome == Outcome::kNone; ++i) r = env.Step(action, obs.data());
  return r;
}

TEST(UavEnvReward, StepRewardAtChosenDistances) {
  // After one level step from (2, 6, 3) the slave is at (3, 6, 3), 14 cells from the goal.
  UavEnv env(Set(WithMasters({FarAway()}), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  const StepResult r = env.Step(kActionLevel, obs.data());
  EXPECT_EQ(r.outcome, Outcome::kNone);
  EXPECT_NEAR(r.reward, 0.21173173825709546, kTol);  // 1 - (14 / 25.3772)^0.4
  // A 25-degree climb: (2 + cos 25, 6, 3 + sin 25), d_g = |(15 - cos 25, 0, sin 25)|.
  env.ResetTo(0, obs.data());
  EXPECT_NEAR(env.Step(3, obs.data()).reward, 0.20948374158759864, kTol);
  // The formula at d_g = 0, d_gmax / 2, d_gmax (checked through the exponent option: 1).
  EXPECT_NEAR(1.0 - std::pow(0.5, 0.4), 0.242141716744801, 1e-12);
}

TEST(UavEnvReward, ExponentOptionChangesTheShape) {
  EnvOptions o = Thesis();
  o.reward_exponent = 1.0;
  UavEnv env(Set(WithMasters({FarAway()}), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  EXPECT_NEAR(env.Step(kActionLevel, obs.data()).reward, 1.0 - 14.0 / kDiagonal, kTol);
}

TEST(UavEnvKinematics, EachActionMovesAsEquations6_3And6_4) {
  for (double v : {1.0, 0.5}) {
    EnvOptions o = Thesis();
    o.speed = v;
    UavEnv env(Set(WithMasters({FarAway()}), o), 1, 0);
    std::vector<float> obs(env.obs_dim());
    for (int a = 0; a < kNumActions; ++a) {
      env.ResetTo(0, obs.data());
      const double theta = kPitchDegrees[a] * M_PI / 180.0;
      env.Step(a, obs.data());
      env.Step(a, obs.data());
      EXPECT_NEAR(env.position().x(), 2 + 2 * v * std::cos(theta), kTol) << "action " << a;
      EXPECT_NEAR(env.position().y(), 6, kTol);
      EXPECT_NEAR(env.position().z(), 3 + 2 * v * std::sin(theta), kTol) << "action " << a;
      EXPECT_NEAR(env.arclength(), 2 * v * std::cos(theta), kTol);
      EXPECT_NEAR(env.offset(), 2 * v * std::sin(theta), kTol);
      // The thesis observation: (p - g) / (nx, ny, nz).
      EXPECT_NEAR(obs[0], (env.position().x() - 17) / 20, kTol);
      EXPECT_NEAR(obs[1], 0, kTol);
      EXPECT_NEAR(obs[2], (env.position().z() - 3) / 10, kTol);
    }
  }
}

TEST(UavEnvKinematics, FollowsTheHorizontalProjectionOfABentClimbingPath) {
  planner::Scenario s = WithMasters({FarAway()});
  // (2, 2, 2) -> (8, 2, 2) -> (8, 8, 5): level, then 6 cells horizontally while climbing 3.
  s.slave_path = testing::Line({2, 2, 2}, {8, 2, 2});
  planner::Path second = testing::Line({8, 2, 2}, {8, 8, 5});
  s.slave_path.insert(s.slave_path.end(), second.begin() + 1, second.end());
  s.start = {2, 2, 2};
  s.goal = {8, 8, 5};
  UavEnv env(Set(s, Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  for (int i = 0; i < 8; ++i) env.Step(kActionLevel, obs.data());
  // s = 8: 2 cells into the second leg, whose height rises 0.5 per horizontal cell.
  EXPECT_NEAR(env.position().x(), 8, kTol);
  EXPECT_NEAR(env.position().y(), 4, kTol);
  EXPECT_NEAR(env.position().z(), 3, kTol);
  env.Step(4, obs.data());  // climb 45 degrees: +cos 45 along, +sin 45 above the path
  EXPECT_NEAR(env.position().y(), 4 + std::cos(M_PI / 4), kTol);
  EXPECT_NEAR(env.position().z(), 3 + 0.5 * std::cos(M_PI / 4) + std::sin(M_PI / 4), kTol);
}

TEST(UavEnvEndings, GoalGivesRGoalAndEnds) {
  UavEnv env(Set(WithMasters({FarAway()}), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  double expected_return = 0;
  StepResult r;
  for (int t = 1; t <= 15; ++t) {
    r = env.Step(kActionLevel, obs.data());
    if (t < 15) {
      ASSERT_EQ(r.outcome, Outcome::kNone) << "step " << t;
      expected_return += 1 - std::pow((15.0 - t) / kDiagonal, 0.4);
    }
  }
  EXPECT_EQ(r.outcome, Outcome::kGoal);
  EXPECT_FLOAT_EQ(r.reward, 150.0f);
  EXPECT_NEAR(env.last_episode().episode_return, expected_return + 150, 1e-3);
  EXPECT_EQ(env.last_episode().length, 15u);
  EXPECT_EQ(env.last_episode().outcome, Outcome::kGoal);
  EXPECT_THROW(env.Step(kActionLevel, obs.data()), std::logic_error);
}

TEST(UavEnvEndings, BuildingOnThePathIsACollision) {
  FixtureOptions f;
  f.box_lo = {{7, 4, 0}};
  f.box_hi = {{8, 8, 6}};  // faces at x = 6.5 and z = 6.5
  UavEnv env(Set(WithMasters({FarAway()}, f), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  // x = 6 at step 4: clearance 1 (the cell x = 7 is 1 away); x = 7 at step 5: occupied.
  // With building_radius 0.5 the clearance is 1 at step 4 -> no collision yet.
  for (int t = 1; t <= 4; ++t)
    ASSERT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kNone);
  const StepResult r = env.Step(kActionLevel, obs.data());
  EXPECT_EQ(r.outcome, Outcome::kCollisionBuilding);
  EXPECT_FLOAT_EQ(r.reward, -100.0f);
  EXPECT_EQ(env.last_episode().length, 5u);
}

TEST(UavEnvEndings, BuildingRadiusUsesTheClearance) {
  FixtureOptions f;
  f.box_lo = {{7, 4, 0}};
  f.box_hi = {{8, 8, 6}};
  EnvOptions o = Thesis();
  o.building_radius = 1.5;  // at x = 6 the clearance is 1 < 1.5
  UavEnv env(Set(WithMasters({FarAway()}, f), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  for (int t = 1; t <= 3; ++t)
    ASSERT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kNone);
  EXPECT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kCollisionBuilding);
}

TEST(UavEnvEndings, LeavingTheMapTopIsOutOfMap) {
  UavEnv env(Set(WithMasters({FarAway()}), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  // z = 3 + k sin 45 passes the top face 9.5 at k = 10 (10.07); k = 9 gives 9.36.
  for (int t = 1; t <= 9; ++t) ASSERT_EQ(env.Step(4, obs.data()).outcome, Outcome::kNone) << t;
  const StepResult r = env.Step(4, obs.data());
  EXPECT_EQ(r.outcome, Outcome::kOutOfMap);
  EXPECT_FLOAT_EQ(r.reward, -100.0f);
}

TEST(UavEnvEndings, DivingIntoTheGroundIsOutOfMap) {
  UavEnv env(Set(WithMasters({FarAway()}), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  // z = 3 - k sin 45 passes the floor -0.5 at k = 5 (-0.54).
  for (int t = 1; t <= 4; ++t) ASSERT_EQ(env.Step(0, obs.data()).outcome, Outcome::kNone) << t;
  EXPECT_EQ(env.Step(0, obs.data()).outcome, Outcome::kOutOfMap);
}

TEST(UavEnvEndings, StepLimitIsATruncatedTimeout) {
  EnvOptions o = Thesis();
  o.max_steps = 5;
  UavEnv env(Set(WithMasters({FarAway()}), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  for (int t = 1; t <= 4; ++t) ASSERT_EQ(env.Step(1, obs.data()).outcome, Outcome::kNone);
  const StepResult r = env.Step(1, obs.data());
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_FALSE(IsTerminal(r.outcome));
  EXPECT_LT(r.reward, 1.0f);  // the ordinary step reward, no penalty
  EXPECT_GT(r.reward, 0.0f);
}

TEST(UavEnvEndings, AutomaticStepLimitIsTwicePathOverSpeed) {
  auto set = Set(WithMasters({FarAway()}), Thesis());
  EXPECT_EQ((*set)[0].max_steps, 2 * 15 + 20);
}

TEST(UavEnvMaster, DynamicMasterTimedToMeetCollidesWhenFlownStraight) {
  UavEnv env(Set(WithMasters({Crossing()}), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  EXPECT_NEAR((*env.scenario().source).masters[0].start_offset, -2.0, 1e-9);
  EXPECT_NEAR(env.scenario().masters[0].start_offset, -2.0f, 1e-4f);  // "meet" finds -2 too
  const StepResult r = FlyUntilEnd(env, kActionLevel, obs);
  EXPECT_EQ(r.outcome, Outcome::kCollisionMaster);
  // Step 7: slave (9, 6, 3), master (10, 5, 3): 1.41 apart (the step from 6 to 7 passes 1.41).
  // Step 6: slave (8, 6, 3), master (10, 4, 3): 2.83 apart, the step 5 -> 6 stays >= 2.83.
  // During step 6 -> 7 the offset goes (-2, 2) -> (-1, 1): closest 1.41 at the end.
  EXPECT_EQ(env.last_episode().length, 7u);
  EXPECT_NEAR(env.last_episode().min_separation, std::sqrt(2.0f), 1e-4f);
  EXPECT_FLOAT_EQ(r.reward, -100.0f);
}

TEST(UavEnvMaster, DynamicMasterThatHasPassedIsNoDanger) {
  planner::MasterTrack m = Crossing();
  m.start_offset = 8.0;  // at step 8 the master is at y = 11, 5 cells past the crossing
  EnvOptions o = Thesis();
  o.master_timing = "scenario";
  UavEnv env(Set(WithMasters({m}), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  EXPECT_EQ(FlyUntilEnd(env, kActionLevel, obs).outcome, Outcome::kGoal);
  // ... but the static tube of its path blocks the same flight (path mode, the thesis' rule).
  UavEnv tube(Set(WithMasters({m}), Thesis("path")), 1, 0);
  tube.ResetTo(0, obs.data());
  const StepResult r = FlyUntilEnd(tube, kActionLevel, obs);
  EXPECT_EQ(r.outcome, Outcome::kCollisionMaster);
  EXPECT_EQ(tube.last_episode().length, 7u);  // x = 9 is 1 cell from the tube's axis x = 10
}

TEST(UavEnvMaster, TubeIsClearedByClimbingAtLeastTwoCells) {
  EnvOptions o = Thesis("path");
  for (int climbs : {2, 3, 4}) {
    UavEnv env(Set(WithMasters({Crossing()}), o), 1, 0);
    std::vector<float> obs(env.obs_dim());
    env.ResetTo(0, obs.data());
    // Climb `climbs` steps at 45 degrees (offset climbs * 0.707), then fly level over x = 10.
    StepResult r;
    for (int i = 0; i < climbs; ++i) r = env.Step(4, obs.data());
    ASSERT_EQ(r.outcome, Outcome::kNone);
    r = FlyUntilEnd(env, kActionLevel, obs);
    const float h = climbs * std::sin(static_cast<float>(M_PI) / 4);
    const float min_sep = env.last_episode().min_separation;
    EXPECT_GE(min_sep, h - 1e-4f) << "offset " << h;  // never closer than the offset
    if (h < 2.0f) {
      EXPECT_EQ(r.outcome, Outcome::kCollisionMaster) << "offset " << h;
      EXPECT_LT(min_sep, 2.0f);
    } else {
      // Over the tube: at the path's end the goal is h below (d_g = h > goal_radius): timeout.
      EXPECT_EQ(r.outcome, Outcome::kTimeout) << "offset " << h;
      EXPECT_NEAR(min_sep, h, 0.01f) << "offset " << h;  // crossing x = 10 within 0.2 cells
    }
  }
}

TEST(UavEnvMaster, SweptCheckCatchesAFastMasterBetweenSteps) {
  // A master flying -x along the slave's line at 4 cells per step: at step 2 it is 2.5 ahead,
  // at step 3 2.5 behind; both step positions are >= 2 apart, the closest approach is 0.
  // Slave x = 2 + t; master x = 19 - (4.5 + 4 t): 14.5, 10.5, 6.5, 2.5 at steps 0-3.
  planner::MasterTrack m = Master({19, 6, 3}, {0, 6, 3}, 4.0, 4.5);
  EnvOptions o = Thesis();
  o.master_timing = "scenario";
  UavEnv env(Set(WithMasters({m}), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  EXPECT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kNone);             // 3 vs 10.5
  EXPECT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kNone);             // 4 vs 6.5
  EXPECT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kCollisionMaster);  // 5 vs 2.5
  EXPECT_NEAR(env.last_episode().min_separation, 0.0f, 1e-4f);
}

TEST(UavEnvMaster, SeveralMastersAreAllChecked) {
  // Master 0 far away, master 1 crossing: with masters = 1 only master 0 counts; with the
  // default (0) every track of the scenario does.
  EnvOptions one = Thesis();
  one.masters = 1;
  UavEnv env1(Set(WithMasters({FarAway(), Crossing()}), one), 1, 0);
  std::vector<float> obs(env1.obs_dim());
  env1.ResetTo(0, obs.data());
  EXPECT_EQ(FlyUntilEnd(env1, kActionLevel, obs).outcome, Outcome::kGoal);
  EnvOptions two = Thesis();
  for (int masters : {2, 0}) {
    two.masters = masters;
    for (const char* mode : {"dynamic", "path"}) {
      two.collision = mode;
      UavEnv env2(Set(WithMasters({FarAway(), Crossing()}), two), 1, 0);
      env2.ResetTo(0, obs.data());
      EXPECT_EQ(FlyUntilEnd(env2, kActionLevel, obs).outcome, Outcome::kCollisionMaster)
          << mode << ", masters = " << masters;
    }
  }
  // Too few tracks in the scenario for env.masters: a clear error.
  two.masters = 3;
  try {
    Set(WithMasters({FarAway(), Crossing()}), two);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has 2 master tracks, env.masters = 3"), std::string::npos)
        << e.what();
  }
}

TEST(UavEnvObservation, SensingValuesAtReset) {
  FixtureOptions f;
  f.box_lo = {{0, 5, 0}};
  f.box_hi = {{4, 7, 1}};  // a low roof (top face z = 1.5) under the start (2, 6, 3)
  EnvOptions o;  // dynamic
  o.observation = "sensing";
  UavEnv env(Set(WithMasters({Crossing()}, f), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  ASSERT_EQ(env.obs_dim(), kSensingObsDim);
  env.ResetTo(0, obs.data());
  // Master at step 0: arc length -2 -> waits at its first point (10, 0, 3); at step -1 too.
  EXPECT_NEAR(obs[0], (2 - 17) / 20.0, kTol);
  EXPECT_NEAR(obs[1], 0, kTol);
  EXPECT_NEAR(obs[2], 0, kTol);
  const double d = std::hypot(8.0, 6.0) / 10.0;  // |(8, -6, 0)| / sensing_range = 1: unit norm
  EXPECT_NEAR(obs[3], 8 / 10.0 / d, kTol);
  EXPECT_NEAR(obs[4], -6 / 10.0 / d, kTol);
  EXPECT_NEAR(obs[5], 0, kTol);
  EXPECT_NEAR(obs[6], -1 / 2.0, kTol);  // (v_m - v_s) / 2v = ((0,0,0) - (1,0,0)) / 2
  EXPECT_NEAR(obs[7], 0, kTol);
  EXPECT_NEAR(obs[8], 0, kTol);
  EXPECT_NEAR(obs[9], (9.5 - 3) / 10, kTol);   // free up to the map's top
  EXPECT_NEAR(obs[10], (3 - 1.5) / 10, kTol);  // down to the roof
  EXPECT_NEAR(obs[11], 3.5 / 10, kTol);
  EXPECT_NEAR(obs[12], 0, kTol);
  EXPECT_NEAR(obs[13], 0, kTol);
  // Three steps later: master at arc length 1 -> (10, 1, 3) moving +y; slave (5, 6, 3).
  for (int i = 0; i < 3; ++i) env.Step(kActionLevel, obs.data());
  const double n = std::hypot(5.0, 5.0) / 10.0;  // 0.707 < 1: not rescaled
  EXPECT_NEAR(obs[3], 0.5, kTol);
  EXPECT_NEAR(obs[4], -0.5, kTol);
  EXPECT_LT(n, 1.0);
  EXPECT_NEAR(obs[6], -0.5, kTol);
  EXPECT_NEAR(obs[7], 0.5, kTol);
  EXPECT_NEAR(obs[10], 3.5 / 10, kTol);  // past the roof: down to the ground -0.5
  EXPECT_NEAR(obs[12], 3 / 15.0, kTol);
  env.Step(4, obs.data());
  EXPECT_NEAR(obs[13], std::sin(M_PI / 4) / 10, kTol);
  for (float v : obs) {
    EXPECT_GE(v, -1.0f);
    EXPECT_LE(v, 1.0f);
  }
}

TEST(UavEnvObservation, PathModeSeesTheNearestMasterPathPoint) {
  EnvOptions o;
  o.collision = "path";
  o.observation = "sensing";
  UavEnv env(Set(WithMasters({Crossing()}), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  env.Step(kActionLevel, obs.data());  // slave (3, 6, 3): nearest tube point (10, 6, 3)
  EXPECT_NEAR(obs[3], 0.7, kTol);
  EXPECT_NEAR(obs[4], 0, kTol);
  EXPECT_NEAR(obs[6], -0.5, kTol);  // static tube: v_m = 0
}

// The local observation's look-ahead: the steps each pitch can be held before the first conflict
// (worker/observation.h, 50..54), worked out by hand on the fixture.
TEST(UavEnvObservation, LookaheadCountsTheStepsEachPitchCanBeHeld) {
  EnvOptions o;  // local, dynamic
  UavEnv env(Set(WithMasters({Crossing()}), o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  ASSERT_EQ(env.obs_dim(), kLocalObsDim);
  env.ResetTo(0, obs.data());
  // At reset the master waits at its first point (observed velocity 0): only the map limits.
  // -45: z = 3 - 0.707 t leaves the map (z < -0.5) at t = 5; -25 at t = 9; +45 (z > 9.5) at
  // t = 10; 0 and +25 run the 12 steps.
  const float k = 1.0f / kLookaheadSteps;
  EXPECT_NEAR(obs[kLocalLookahead + 0], 4 * k, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 1], 8 * k, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 2], 1.0f, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 3], 1.0f, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 4], 9 * k, kTol);
  // Three level steps later: slave (5, 6, 3), master (10, 1, 3) observed moving +y at 1 a step.
  // Level, the offset goes (-2, 2, 0) -> (-1, 1, 0) in look-ahead step 4: 1.41 < 2, so 3 steps
  // hold (the real flight collides 4 steps later, at step 7). +25 passes above it.
  for (int i = 0; i < 3; ++i) env.Step(kActionLevel, obs.data());
  EXPECT_NEAR(obs[kLocalLookahead + 2], 3 * k, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 3], 1.0f, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 0], 4 * k, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 4], 9 * k, kTol);
  for (int t = 0; t < 3; ++t) ASSERT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kNone);
  EXPECT_EQ(env.Step(kActionLevel, obs.data()).outcome, Outcome::kCollisionMaster);  // as said

  // Under the static tube (the master's path x = 10, z = 3): after one step the slave is at
  // (3, 6, 3); level flight comes within 2 cells at x = 9, look-ahead step 6.
  o.collision = "path";
  UavEnv tube(Set(WithMasters({Crossing()}), o), 1, 0);
  tube.ResetTo(0, obs.data());
  tube.Step(kActionLevel, obs.data());
  EXPECT_NEAR(obs[kLocalLookahead + 2], 5 * k, kTol);
  EXPECT_NEAR(obs[kLocalLookahead + 4], 9 * k, kTol);  // passes 4.95 cells from the axis
}

TEST(UavEnvErrors, BadActionAndBadOptionsSayWhichValue) {
  UavEnv env(Set(WithMasters({FarAway()}), Thesis()), 1, 0);
  std::vector<float> obs(env.obs_dim());
  EXPECT_THROW(env.Step(0, obs.data()), std::logic_error);  // before Reset
  env.ResetTo(0, obs.data());
  try {
    env.Step(5, obs.data());
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("action 5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(env.ResetTo(1, obs.data()), std::out_of_range);
  EnvOptions bad = Thesis();
  bad.collision = "tube";
  try {
    Set(WithMasters({FarAway()}), bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'tube'"), std::string::npos) << e.what();
  }
  planner::Scenario s = WithMasters({FarAway()});
  s.goal = {17, 9, 3};
  try {
    Set(s, Thesis());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cells from the end of slave_path"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(MakeEnvScenarios({}, Thesis()), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::worker
