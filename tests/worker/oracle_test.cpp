// The oracle (worker/oracle.h) on hand-made scenarios (tests/worker/fixtures.h): its transition
// rule is Step's, the flights it finds reach the goal when Step flies them, and the avoidability
// check keeps a crossing a climb escapes and drops an encounter that walls off the path.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/worker/fixtures.h"
#include "worker/baselines.h"
#include "worker/oracle.h"

namespace wingman::worker {
namespace {

using testing::BaseScenario;
using testing::Crossing;
using testing::FixtureOptions;
using testing::Master;

EnvOptions Options(const char* collision = "dynamic") {
  EnvOptions o;
  o.collision = collision;
  o.masters = 0;  // every track
  return o;
}

std::shared_ptr<const EnvScenarios> Set(std::vector<planner::Scenario> v, const EnvOptions& o) {
  return MakeEnvScenarios(std::move(v), o);
}

planner::Scenario WithMasters(std::vector<planner::MasterTrack> masters, FixtureOptions f = {}) {
  planner::Scenario s = BaseScenario(f);
  s.masters = std::move(masters);
  return s;
}

// Three masters hovering above one another at x = 10 on the slave's path (z = 1, 4.5, 8; the map
// is 10 cells high, the separation 2): every height the slave can pass at is within 2 cells of one.
planner::Scenario Wall() {
  return WithMasters({Master({10, 6, 1}, {10, 6.2, 1}), Master({10, 6, 4.5}, {10, 6.2, 4.5}),
                      Master({10, 6, 8}, {10, 6.2, 8})});
}

// A building on the path after the crossing, so that flights must also clear it.
FixtureOptions Building() {
  FixtureOptions f;
  f.box_lo = {{13, 4, 0}};
  f.box_hi = {{14, 8, 4}};
  return f;
}

TEST(Oracle, TransitionIsStepsRule) {
  for (const char* mode : {"dynamic", "path"}) {
    auto set = Set({WithMasters({Crossing()}, Building())}, Options(mode));
    UavEnv env(set, 3, 0);
    std::vector<float> obs(env.obs_dim());
    std::mt19937 rng(7);
    for (int episode = 0; episode < 200; ++episode) {
      env.ResetTo(0, obs.data());
      while (!env.done()) {
        const int a = static_cast<int>(rng() % kNumActions);
        float s2, h2;
        const Outcome predicted = env.Transition(env.arclength(), env.offset(), env.step(), a, &s2, &h2);
        const StepResult r = env.Step(a, obs.data());
        ASSERT_FLOAT_EQ(env.arclength(), s2) << mode;
        ASSERT_FLOAT_EQ(env.offset(), h2) << mode;
        // Transition leaves the timeout out (it is Step's step counter).
        ASSERT_EQ(predicted, r.outcome == Outcome::kTimeout ? Outcome::kNone : r.outcome) << mode;
      }
    }
  }
}

TEST(Oracle, ItsFlightReachesTheGoalWhereStraightCollides) {
  for (const char* mode : {"dynamic", "path"}) {
    auto set = Set({WithMasters({Crossing()}, Building())}, Options(mode));
    UavEnv env(set, 1, 0);
    std::vector<float> obs(env.obs_dim());
    env.ResetTo(0, obs.data());
    StepResult r;
    while (r.outcome == Outcome::kNone) r = env.Step(StraightAction(), obs.data());
    EXPECT_NE(r.outcome, Outcome::kGoal) << mode;

    env.ResetTo(0, obs.data());
    const OracleSummary plan = SolveEpisode(env);
    ASSERT_TRUE(plan.solved) << mode;
    EXPECT_GT(plan.expanded, 0);
    r = {};
    for (int a : plan.actions) {
      ASSERT_EQ(r.outcome, Outcome::kNone) << mode << ": the flight ended before its last action";
      r = env.Step(a, obs.data());
    }
    EXPECT_EQ(r.outcome, Outcome::kGoal) << mode;
    EXPECT_GE(env.min_separation(), 2.0f) << mode;
  }
}

TEST(Oracle, FindsNoFlightThroughAWallOfMasters) {
  auto set = Set({Wall()}, Options());
  UavEnv env(set, 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  const OracleSummary plan = SolveEpisode(env, OracleOptions{0.125f, 1 << 16});
  EXPECT_FALSE(plan.solved);
  EXPECT_TRUE(plan.actions.empty());
}

TEST(Oracle, AvoidabilityCheckKeepsTheCrossingAndDropsTheWall) {
  std::vector<planner::Scenario> v = {WithMasters({Crossing()}), Wall(), WithMasters({Crossing()}, Building())};
  v[0].map_id = "crossing";
  v[2].map_id = "crossing-building";
  EnvOptions o = Options();
  o.master_speed_scale = {2.0, 2.0};  // the check flies the masters at their nominal speed
  AvoidableSummary summary;
  const std::vector<planner::Scenario> kept = KeepAvoidable(v, o, &summary);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].map_id, "crossing");
  EXPECT_EQ(kept[1].map_id, "crossing-building");
  EXPECT_EQ(summary.checked, 3);
  EXPECT_EQ(summary.rejected, 1);
}

TEST(Oracle, RejectsBadOptionsAndEndedEpisodes) {
  auto set = Set({WithMasters({Crossing()})}, Options());
  UavEnv env(set, 1, 0);
  EXPECT_THROW(SolveEpisode(env), std::logic_error);  // before the first Reset
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  EXPECT_THROW(SolveEpisode(env, OracleOptions{0.0f, 16}), std::invalid_argument);
  EXPECT_THROW(SolveEpisode(env, OracleOptions{0.5f, 0}), std::invalid_argument);
  std::string error;
  EXPECT_FALSE((OracleOptions{-1.0f, 16}).IsValid(&error));
  EXPECT_NE(error.find("-1"), std::string::npos);
}

}  // namespace
}  // namespace wingman::worker

namespace wingman::worker {
namespace {

// EnvBatch::Guide: with fraction 1 every episode flies the oracle's flight (the crossing with a building,
// which straight flight does not survive, then ends at the goal); with fraction 0 the actions
// stay; in between, the share of guided episodes is the fraction (binomial, 6 sigma); and the
// environments' own random streams are untouched (the same observations with fraction 0 as
// with no Guide call).
struct Flown {
  std::vector<float> obs;  // the last observations
  int64_t episodes = 0, goals = 0, guided = 0, unguided = 0;
};

Flown FlyStraightGuided(std::shared_ptr<const EnvScenarios> set, double fraction, bool call) {
  const int E = 4;
  EnvBatch batch(std::move(set), E, 11);
  batch.Reset();
  std::vector<int32_t> actions(E);
  std::vector<EpisodeEnd> ended;
  Flown f;
  for (int t = 0; t < 4000; ++t) {
    std::fill(actions.begin(), actions.end(), StraightAction());
    if (call) batch.Guide(fraction, actions);
    batch.Step(actions);
    ended.clear();
    batch.TakeEnded(&ended);
    for (const EpisodeEnd& e : ended) {
      ++f.episodes;
      f.goals += e.success ? 1 : 0;
    }
  }
  f.obs.assign(batch.obs(), batch.obs() + static_cast<size_t>(E) * batch.obs_dim());
  f.guided = batch.guided_episodes();
  f.unguided = batch.unguided_episodes();
  return f;
}

TEST(Oracle, GuideFliesTheTeachersFlightForTheDrawnShareOfEpisodes) {
  auto set = Set({WithMasters({Crossing()}, Building())}, Options());
  const Flown plain = FlyStraightGuided(set, 0.0, false);
  ASSERT_GT(plain.episodes, 100);
  EXPECT_EQ(plain.goals, 0);  // straight flight never survives this crossing
  const Flown none = FlyStraightGuided(set, 0.0, true);
  EXPECT_EQ(none.obs, plain.obs);
  EXPECT_EQ(none.goals, 0);
  EXPECT_EQ(none.guided, 0);

  const Flown all = FlyStraightGuided(set, 1.0, true);
  ASSERT_GT(all.episodes, 100);
  EXPECT_EQ(all.goals, all.episodes);
  EXPECT_GE(all.guided, all.episodes);  // and the episodes under way that began with a Guide
  EXPECT_LE(all.guided, all.episodes + 4);
  EXPECT_EQ(all.unguided, 0);

  const Flown part = FlyStraightGuided(set, 0.3, true);
  const double n = static_cast<double>(part.episodes);
  EXPECT_NEAR(static_cast<double>(part.guided) / n, 0.3, 6.0 * std::sqrt(0.3 * 0.7 / n));
  EXPECT_NEAR(static_cast<double>(part.goals), static_cast<double>(part.guided), 4.0);
}

TEST(Oracle, GuideLeavesEpisodesItFindsNoFlightFor) {
  auto set = Set({Wall()}, Options());
  EnvBatch batch(set, 2, 5);
  batch.Reset();
  std::vector<int32_t> actions(2, 1);
  batch.Guide(1.0, actions);
  EXPECT_EQ(actions, std::vector<int32_t>(2, 1));
  EXPECT_EQ(batch.unguided_episodes(), 2);
  EXPECT_EQ(batch.guided_episodes(), 0);
}

}  // namespace
}  // namespace wingman::worker
