// EnvBatch (auto-reset, SoA outputs), determinism under seeds, the precomputed tables and the
// inlined look-ups against their definitions.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <span>

#include "planner/random.h"
#include "tests/worker/fixtures.h"
#include "worker/baselines.h"
#include "worker/env_batch.h"

namespace wingman::worker {
namespace {

using testing::BaseScenario;
using testing::Crossing;
using testing::FarAway;
using testing::Master;

// Three scenarios: a crossing master, a far master, a crossing master on a box map.
std::shared_ptr<const EnvScenarios> ThreeScenarios(EnvOptions o) {
  std::vector<planner::Scenario> v;
  for (int i = 0; i < 3; ++i) {
    testing::FixtureOptions f;
    if (i == 2) {
      f.box_lo = {{12, 0, 0}};
      f.box_hi = {{13, 3, 5}};
    }
    planner::Scenario s = BaseScenario(f);
    if (i == 1) {  // the same map object as scenario 0
      s.map = v[0].map;
      s.clearance = v[0].clearance;
    }
    s.masters = {i == 1 ? FarAway() : Crossing()};
    s.place = static_cast<planner::ConflictPlace>(i);
    v.push_back(std::move(s));
  }
  return MakeEnvScenarios(std::move(v), o);
}

TEST(EnvBatch, AutoResetKeepsTheFinalObservation) {
  EnvOptions o;
  o.observation = "thesis";
  o.max_steps = 3;
  EnvBatch batch(ThreeScenarios(o), 2, 7, ScenarioOrder::kCycle);
  ASSERT_EQ(batch.obs_dim(), 3);
  batch.Reset();
  EXPECT_EQ(batch.env(0).scenario_index(), 0u);
  EXPECT_EQ(batch.env(1).scenario_index(), 1u);
  // Both fly level: after 3 steps at (5, 6, 3), obs = ((5 - 17) / 20, 0, 0), truncated.
  std::vector<int32_t> actions = {kActionLevel, kActionLevel};
  batch.Step(actions);
  batch.Step(actions);
  EXPECT_EQ(batch.truncated()[0], 0);
  batch.Step(actions);
  for (int e = 0; e < 2; ++e) {
    EXPECT_EQ(batch.truncated()[e], 1);
    EXPECT_EQ(batch.terminal()[e], 0);
    EXPECT_NEAR(batch.final_obs()[3 * e], (5.0 - 17) / 20, 1e-6);
    EXPECT_EQ(batch.next_obs(e), batch.final_obs() + 3 * e);
    // The new episode's first observation: back at the start (2, 6, 3).
    EXPECT_NEAR(batch.obs()[3 * e], (2.0 - 17) / 20, 1e-6);
    EXPECT_EQ(batch.env(e).step(), 0);
  }
  // kCycle: env 0 flies 0, 2, 1, ...; env 1 flies 1, 0, 2, ...
  EXPECT_EQ(batch.env(0).scenario_index(), 2u);
  EXPECT_EQ(batch.env(1).scenario_index(), 0u);
  const auto finished = batch.TakeFinished();
  ASSERT_EQ(finished.size(), 2u);
  EXPECT_EQ(finished[0].outcome, Outcome::kTimeout);
  EXPECT_EQ(finished[0].length, 3u);
  EXPECT_EQ(finished[0].scenario, "fixture/near-start/0");
  // Path recorded every 2nd step plus the last: steps 0, 2, 3.
  ASSERT_EQ(finished[0].path.size(), 9u);
  EXPECT_FLOAT_EQ(finished[0].path[3], 4.0f);
  EXPECT_FLOAT_EQ(finished[0].path[6], 5.0f);
  EXPECT_EQ(batch.counts()[Outcome::kTimeout], 2u);
  EXPECT_EQ(batch.env_steps(), 6u);
  // The next step is an ordinary one again; next_obs is the obs row.
  batch.Step(actions);
  EXPECT_EQ(batch.truncated()[0], 0);
  EXPECT_EQ(batch.next_obs(0), batch.obs());
  EXPECT_TRUE(batch.TakeFinished().empty());
}

TEST(EnvBatch, TerminalStepsAndMessages) {
  EnvOptions o;
  EnvBatch batch(ThreeScenarios(o), 3, 7, ScenarioOrder::kCycle);
  batch.Reset();
  std::vector<int32_t> actions(3, kActionLevel);
  int terminal = 0;
  for (int t = 0; t < 20; ++t) {
    batch.Step(actions);
    for (int e = 0; e < 3; ++e) terminal += batch.terminal()[e];
  }
  const auto finished = batch.TakeFinished();
  EXPECT_EQ(static_cast<int>(finished.size()), terminal);
  // Scenario 0 and 2: the crossing master at step 7; scenario 1: the goal at step 15.
  int goals = 0, masters = 0;
  for (const auto& ep : finished) {
    if (ep.outcome == Outcome::kGoal) ++goals;
    if (ep.outcome == Outcome::kCollisionMaster) ++masters;
  }
  EXPECT_EQ(goals, 1);
  EXPECT_GE(masters, 2);
  const EpisodeSummaryMessage m = ToMessage(finished[0], "run", 3, 9, 100);
  EXPECT_EQ(m.outcome, "collision_master");
  EXPECT_EQ(m.length, 7u);
  EXPECT_EQ(m.worker_id, 3u);
  EXPECT_EQ(m.path.size() % 3, 0u);
  EXPECT_FLOAT_EQ(m.episode_return, finished[0].episode_return);
  EXPECT_THROW(batch.Step(std::vector<int32_t>(2, 0)), std::invalid_argument);
}

// EnvBatch through the environment contract (common/vec_env.h), against a copy of each of its
// environments stepped alone (same scenarios, seed and env id, hence the same scenario draws): s'
// of an env that ended is its final observation and obs() the reset one; TakeEnded gives one
// record per env whose terminal or truncated is set, with the outcome, success = goal and the
// extras the worker publishes.
TEST(EnvBatch, MeetsTheVecEnvContract) {
  EnvOptions o;
  o.max_steps = 20;
  const auto set = ThreeScenarios(o);
  const int E = 4;
  const uint64_t seed = 5;
  EnvBatch batch(set, E, seed);
  std::vector<UavEnv> alone;
  alone.reserve(E);
  for (int e = 0; e < E; ++e) alone.emplace_back(set, seed, e);
  VecEnv& env = batch;
  ASSERT_EQ(env.num_envs(), E);
  ASSERT_EQ(env.num_actions(), kNumActions);
  const std::span<const char* const> names = env.outcome_names();
  ASSERT_EQ(static_cast<int>(names.size()), kNumOutcomes);
  for (int k = 0; k < kNumOutcomes; ++k) EXPECT_STREQ(names[k], ToString(static_cast<Outcome>(k)));

  const int D = env.obs_dim();
  std::vector<float> expected(D);
  auto row_is = [&](const float* row) { return std::equal(expected.begin(), expected.end(), row); };
  env.Reset();
  for (int e = 0; e < E; ++e) {
    alone[e].Reset(expected.data());
    EXPECT_TRUE(row_is(env.obs() + e * D)) << "env " << e;
  }
  // Envs 0-2 fly level (a collision with the crossing master, or the far master's goal); env 3
  // flies at random (out of the map, buildings, timeouts).
  std::mt19937 rng(3);
  std::uniform_int_distribution<int32_t> random_action(0, kNumActions - 1);
  std::vector<int32_t> actions(E, kActionLevel);
  std::vector<EpisodeEnd> ended;
  std::array<int, kNumOutcomes> seen{};
  for (int t = 0; t < 200; ++t) {
    actions[3] = random_action(rng);
    env.Step(actions);
    ended.clear();
    env.TakeEnded(&ended);
    size_t k = 0;
    for (int e = 0; e < E; ++e) {
      const StepResult r = alone[e].Step(actions[e], expected.data());
      EXPECT_EQ(env.terminal()[e], IsTerminal(r.outcome)) << "env " << e << " step " << t;
      EXPECT_EQ(env.truncated()[e], r.outcome == Outcome::kTimeout) << "env " << e << " step " << t;
      EXPECT_TRUE(row_is(env.next_obs(e))) << "s' of env " << e << " at step " << t;
      if (r.outcome == Outcome::kNone) {
        EXPECT_EQ(env.next_obs(e), env.obs() + e * D);
        continue;
      }
      ++seen[static_cast<int>(r.outcome)];
      const EpisodeRecord rec = alone[e].TakeLastEpisode();
      ASSERT_LT(k, ended.size()) << "no record for env " << e << " at step " << t;
      const EpisodeEnd& end = ended[k++];
      EXPECT_EQ(end.env, e);
      EXPECT_EQ(end.outcome, static_cast<int>(r.outcome));
      EXPECT_EQ(end.success, r.outcome == Outcome::kGoal);
      EXPECT_EQ(end.episode_return, rec.episode_return);
      EXPECT_EQ(end.length, rec.length);
      EXPECT_EQ(end.min_separation, rec.min_separation);
      EXPECT_EQ(end.scenario, planner::ToString(rec.place));
      EXPECT_EQ(end.path, rec.path);
      EXPECT_EQ(end.planned_path.size(), 3 * rec.source->slave_path.size());
      EXPECT_EQ(end.master_path.size(), 3 * rec.source->masters.front().path.size());
      alone[e].Reset(expected.data());
      EXPECT_TRUE(row_is(env.obs() + e * D)) << "reset obs of env " << e << " at step " << t;
    }
    EXPECT_EQ(k, ended.size()) << "records for envs that did not end, step " << t;
  }
  EXPECT_GT(seen[static_cast<int>(Outcome::kGoal)], 0);
  EXPECT_GT(seen[static_cast<int>(Outcome::kCollisionMaster)], 0);
  ended.clear();
  env.TakeEnded(&ended);
  EXPECT_TRUE(ended.empty());  // each episode is taken once
}

// Runs `steps` random steps; returns all rewards and observations.
std::vector<float> Trace(uint64_t seed, int steps) {
  EnvOptions o;
  o.max_steps = 12;
  EnvBatch batch(ThreeScenarios(o), 4, seed);
  batch.Reset();
  std::vector<float> trace(batch.obs(), batch.obs() + 4 * batch.obs_dim());
  std::vector<int32_t> actions(4);
  for (int t = 0; t < steps; ++t) {
    BaselineActions(Baseline::kRandom, batch, actions);
    batch.Step(actions);
    trace.insert(trace.end(), batch.obs(), batch.obs() + 4 * batch.obs_dim());
    trace.insert(trace.end(), batch.reward(), batch.reward() + 4);
    for (int e = 0; e < 4; ++e) trace.push_back(static_cast<float>(batch.env(e).scenario_index()));
  }
  return trace;
}

TEST(EnvBatch, DeterministicUnderSeeds) {
  EXPECT_EQ(Trace(5, 60), Trace(5, 60));
  EXPECT_NE(Trace(5, 60), Trace(6, 60));
}

TEST(EnvBatch, EnvsDrawTheirOwnScenarioSequences) {
  EnvOptions o;
  o.max_steps = 1;
  EnvBatch batch(ThreeScenarios(o), 2, 11);
  batch.Reset();
  std::vector<size_t> a, b;
  std::vector<int32_t> actions(2, kActionLevel);
  for (int t = 0; t < 40; ++t) {
    batch.Step(actions);
    a.push_back(batch.env(0).scenario_index());
    b.push_back(batch.env(1).scenario_index());
  }
  EXPECT_NE(a, b);
  for (size_t i = 0; i < 3; ++i) {  // every scenario drawn by env 0
    EXPECT_NE(std::find(a.begin(), a.end(), i), a.end()) << i;
  }
}

TEST(Tables, InlinedTrilinearMatchesThePlannersInterpolation) {
  testing::FixtureOptions f;
  f.box_lo = {{5, 3, 0}, {12, 7, 2}};
  f.box_hi = {{7, 5, 6}, {14, 9, 4}};
  const planner::Scenario s = BaseScenario(f);
  const FieldView view{s.clearance->values.data(), s.clearance->nx, s.clearance->ny,
                       s.clearance->nz};
  planner::Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(rng.Uniform(-1.0, 21.0), rng.Uniform(-1.0, 13.0), rng.Uniform(-1, 11));
    EXPECT_NEAR(view.Interpolate(p.cast<float>()), s.clearance->Interpolate(p), 2e-4)
        << p.transpose();
  }
}

TEST(Tables, ArcTableByHorizontalArcLength) {
  // (0, 0, 0) -> (3, 4, 0) -> (3, 4, 5) (a vertical leg) -> (6, 8, 5): horizontal length 10.
  const planner::Path path = {{0, 0, 0}, {3, 4, 0}, {3, 4, 5}, {6, 8, 5}};
  const ArcTable table(path, /*horizontal=*/true, 0.125);
  EXPECT_FLOAT_EQ(table.length(), 10.0f);
  const Eigen::Vector3f a = table.At(2.5f), b = table.At(7.5f), c = table.At(99.0f);
  EXPECT_NEAR((a - Eigen::Vector3f(1.5f, 2, 0)).norm(), 0, 1e-5);
  EXPECT_NEAR((b - Eigen::Vector3f(4.5f, 6, 5)).norm(), 0, 1e-5);
  EXPECT_NEAR((c - Eigen::Vector3f(6, 8, 5)).norm(), 0, 1e-6);  // clamped to the end
  const ArcTable full(path, /*horizontal=*/false, 0.125);
  EXPECT_FLOAT_EQ(full.length(), 15.0f);
  EXPECT_NEAR((full.At(7.5f) - Eigen::Vector3f(3, 4, 2.5f)).norm(), 0, 1e-5);
  EXPECT_THROW(ArcTable({}, true, 0.1), std::invalid_argument);
}

TEST(Tables, MasterTubeLookUpIsExact) {
  // A bent master path (an L with a climb) and a second, straight one.
  planner::Path bent = testing::Line({2, 2, 2}, {12, 2, 5});
  const planner::Path leg = testing::Line({12, 2, 5}, {12, 10, 5}, 0.7);
  bent.insert(bent.end(), leg.begin() + 1, leg.end());
  const planner::Path straight = testing::Line({0, 11, 8}, {19, 6, 1});
  const MasterPathField field({&bent, &straight}, 20, 12, 10, /*exact_radius=*/3.0f);
  planner::Rng rng(9);
  int near = 0;
  for (int i = 0; i < 20000; ++i) {  // the map and a margin outside it
    const Eigen::Vector3f p(rng.Uniform(-2.0, 21.0), rng.Uniform(-2.0, 13.0), rng.Uniform(-2.0, 11.0));
    const auto fast = field.Query(p);
    const auto exact = field.QueryExact(p);
    near += exact.distance < 3.0f;
    ASSERT_NEAR(fast.distance, exact.distance, 1e-5) << p.transpose();
    ASSERT_NEAR((fast.point - exact.point).norm(), 0.0f, 1e-4) << p.transpose();
  }
  EXPECT_GT(near, 1000);  // the candidate lists were exercised
  // Near the tube a query reads a few candidate segments, not all of them.
  const PathTube tube(bent, 20, 12, 10, 3.0f);
  EXPECT_GT(tube.near_cells(), 100u);
  EXPECT_LT(tube.near_cells(), 20u * 12u * 10u);
}

TEST(Tables, PreparedTablesAreSharedAcrossScenarios) {
  EnvOptions o;
  o.collision = "path";
  auto set = ThreeScenarios(o);
  // Scenarios 0 and 2 have the same master path: one tube table. Scenarios 0 and 1 share their
  // map object: one vertical clearance table; scenario 2 has another map.
  EXPECT_EQ((*set)[0].tube->tubes().at(0).get(), (*set)[2].tube->tubes().at(0).get());
  EXPECT_NE((*set)[0].tube->tubes().at(0).get(), (*set)[1].tube->tubes().at(0).get());
  EXPECT_EQ((*set)[0].vertical.get(), (*set)[1].vertical.get());
  EXPECT_NE((*set)[0].vertical.get(), (*set)[2].vertical.get());
}

}  // namespace
}  // namespace wingman::worker
