// The local observation's look-ahead (UavEnv::WriteLookahead skips building checks with a cell
// table and shares path look-ups between actions) against the rule written out plainly: every
// value bit-identical over random flights on the hand-made fixtures and a generated city, in both
// collision modes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "planner/scenario_generator.h"
#include "tests/worker/fixtures.h"
#include "worker/uav_env.h"

namespace wingman::worker {
namespace {

using testing::BaseScenario;
using testing::Crossing;
using testing::FixtureOptions;
using testing::Master;

float SweptDistance2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float bb = b.squaredNorm();
  const float tau = bb > 0.0f ? std::clamp(-a.dot(b) / bb, 0.0f, 1.0f) : 0.0f;
  return (a + tau * b).squaredNorm();
}

// The first two endings: outside the map box, in an occupied cell or closer than `radius` to a
// building by the interpolated clearance.
bool ReferenceBlocked(const PreparedScenario& sc, const Eigen::Vector3f& p, float radius) {
  if (!(p.x() >= -0.5f && p.y() >= -0.5f && p.z() >= -0.5f && p.x() <= sc.extent.x() - 0.5f &&
        p.y() <= sc.extent.y() - 0.5f && p.z() <= sc.extent.z() - 0.5f)) {
    return true;
  }
  const FieldView& f = sc.clearance;
  const Eigen::Vector3i c = CellOf(p, f.nx, f.ny, f.nz);
  return sc.occupancy[f.Index(c.x(), c.y(), c.z())] != 0 || f.Interpolate(p) < radius;
}

// The look-ahead rule (worker/observation.h): for each pitch, the steps (of 12) it can be held
// before a map, building or master conflict, stopping at the goal; masters fly on at their
// observed velocity, or the static tube.
std::array<float, kNumActions> ReferenceLookahead(const UavEnv& env, const EnvOptions& o,
                                                  int* blocked_mismatches) {
  const PreparedScenario& sc = env.scenario();
  constexpr float kDegToRad = 3.14159265358979323846f / 180.0f;
  std::array<float, kNumActions> dx, dz;
  for (int a = 0; a < kNumActions; ++a) {
    const double theta = kPitchDegrees[a] * kDegToRad;
    dx[a] = static_cast<float>(o.speed * std::cos(theta));
    dz[a] = static_cast<float>(o.speed * std::sin(theta));
  }
  dz[kActionLevel] = 0.0f;
  const float sep = static_cast<float>(o.master_separation), sep2 = sep * sep;
  const float goal_r2 = static_cast<float>(o.goal_radius * o.goal_radius);
  const float radius = static_cast<float>(o.building_radius);
  const float length = sc.slave.length();
  std::vector<const SeenMaster*> near;
  if (env.dynamic_rule()) {
    for (const SeenMaster& m : env.observed_masters()) {
      if (!m.seen) break;
      const float reach = sep + (1.42f * dx[kActionLevel] + m.vel.norm()) * kLookaheadSteps;
      if ((m.point - env.position()).squaredNorm() < reach * reach) near.push_back(&m);
    }
  }
  std::array<float, kNumActions> out;
  for (int a = 0; a < kNumActions; ++a) {
    float s = env.arclength(), h = env.offset();
    Eigen::Vector3f prev = env.position();
    int free = kLookaheadSteps;
    for (int t = 1; t <= kLookaheadSteps; ++t) {
      s = std::min(s + dx[a], length);
      h += dz[a];
      const Eigen::Vector3f p = env.SlaveAt(s, h);
      bool conflict = ReferenceBlocked(sc, p, radius);
      *blocked_mismatches += conflict != env.Blocked(p);
      if (!conflict && env.dynamic_rule()) {
        for (const SeenMaster* m : near) {
          const Eigen::Vector3f before = m->point + m->vel * static_cast<float>(t - 1);
          const Eigen::Vector3f d = prev - before;
          conflict = conflict || SweptDistance2(d, (p - (before + m->vel)) - d) < sep2;
        }
      } else if (!conflict) {
        conflict = sc.tube->Query(p).distance < sep;
      }
      if (conflict) {
        free = t - 1;
        break;
      }
      if ((sc.goal - p).squaredNorm() < goal_r2) break;
      prev = p;
    }
    out[a] = static_cast<float>(free) * (1.0f / kLookaheadSteps);
  }
  return out;
}

struct Tally {
  int states = 0;
  int blocked_mismatches = 0;
  std::array<int, kLookaheadSteps + 1> counts{};  // look-ahead values seen, by step count
};

// Flies `envs` environments with random actions (resetting the finished ones) and compares
// every observation's look-ahead with the reference.
void ExpectLookaheadMatches(const std::vector<planner::Scenario>& scenarios, const EnvOptions& o,
                            int envs, int steps, Tally* tally) {
  auto set = MakeEnvScenarios(scenarios, o);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> action(0, kNumActions - 1);
  for (int e = 0; e < envs; ++e) {
    UavEnv env(set, 3, e);
    std::vector<float> obs(env.obs_dim());
    ASSERT_EQ(env.obs_dim(), kLocalObsDim);
    env.Reset(obs.data());
    for (int i = 0; i < steps; ++i) {
      const std::array<float, kNumActions> want =
          ReferenceLookahead(env, o, &tally->blocked_mismatches);
      for (int a = 0; a < kNumActions; ++a) {
        ASSERT_EQ(obs[kLocalLookahead + a], want[a])
            << "env " << e << " step " << i << " action " << a << " scenario "
            << env.scenario().name << " s " << env.arclength() << " h " << env.offset();
        ++tally->counts[static_cast<int>(std::lround(want[a] * kLookaheadSteps))];
      }
      ++tally->states;
      if (env.Step(action(rng), obs.data()).outcome != Outcome::kNone) env.Reset(obs.data());
    }
  }
}

// The fixture map with two buildings beside and across the slave's path, and masters crossing
// it and flying towards it.
std::vector<planner::Scenario> Fixtures() {
  std::vector<planner::Scenario> out;
  planner::Scenario open = BaseScenario();
  open.masters = {Crossing()};
  out.push_back(open);
  FixtureOptions f;
  f.box_lo = {{6, 2, 0}, {12, 7, 0}};
  f.box_hi = {{8, 4, 5}, {13, 9, 2}};
  planner::Scenario built = BaseScenario(f);
  built.masters = {Crossing(), Master({17, 6, 5}, {2, 6, 3}, 0.8, 0.0)};
  out.push_back(built);
  return out;
}

const std::vector<planner::Scenario>& City() {
  static const std::vector<planner::Scenario> set = [] {
    planner::ScenarioOptions o = planner::ScenarioOptions::Small();
    o.held_out = 0;
    o.held_out_maps.clear();
    planner::ScenarioLibrary lib(o, 2);
    return lib.Train();
  }();
  return set;
}

EnvOptions Options(const char* collision, double building_radius, double noise) {
  EnvOptions o;  // local observation
  o.collision = collision;
  o.masters = 0;
  o.building_radius = building_radius;
  o.sensing_noise = noise;
  o.sensing_miss = noise > 0.0 ? 0.2 : 0.0;
  return o;
}

TEST(UavEnvObservation, LookaheadMatchesTheReferenceRuleOnTheFixtures) {
  Tally tally;
  for (const char* collision : {"dynamic", "path"}) {
    for (double radius : {0.5, 1.7}) {
      SCOPED_TRACE(std::string(collision) + " radius " + std::to_string(radius));
      ExpectLookaheadMatches(Fixtures(), Options(collision, radius, 0.5), 6, 400, &tally);
    }
  }
  EXPECT_EQ(tally.blocked_mismatches, 0);
  EXPECT_GT(tally.counts[0], 0);  // blocked at once, cut short and free pitches all occur
  EXPECT_GT(tally.counts[kLookaheadSteps], 0);
  int partial = 0;
  for (int k = 1; k < kLookaheadSteps; ++k) partial += tally.counts[k];
  EXPECT_GT(partial, tally.states / 10);
}

TEST(UavEnvObservation, LookaheadMatchesTheReferenceRuleOnAGeneratedCity) {
  ASSERT_FALSE(City().empty());
  Tally tally;
  for (const char* collision : {"dynamic", "path"}) {
    SCOPED_TRACE(collision);
    ExpectLookaheadMatches(City(), Options(collision, 0.5, 0.0), 8, 600, &tally);
    EnvOptions mixed = Options(collision, 1.0, 0.3);
    mixed.path_fraction = std::string(collision) == "dynamic" ? 0.5 : 0.0;
    ExpectLookaheadMatches(City(), mixed, 4, 600, &tally);
  }
  EXPECT_EQ(tally.blocked_mismatches, 0);
  EXPECT_GT(tally.counts[0], 0);
  EXPECT_GT(tally.counts[kLookaheadSteps], 0);
  int partial = 0;
  for (int k = 1; k < kLookaheadSteps; ++k) partial += tally.counts[k];
  EXPECT_GT(partial, 0);
}

// Blocked (with the cell table) against the full check at random points of the map box and a
// little beyond, near the buildings as much as away from them.
TEST(UavEnvObservation, BlockedMatchesTheFullBuildingAndMapCheck) {
  std::vector<planner::Scenario> maps = Fixtures();
  maps.push_back(City().front());
  for (double radius : {0.5, 1.0, 1.7, 2.6}) {
    auto set = MakeEnvScenarios(maps, Options("dynamic", radius, 0.0));
    for (size_t i = 0; i < set->size(); ++i) {
      UavEnv env(set, 1, 0);
      std::vector<float> obs(env.obs_dim());
      env.ResetTo(i, obs.data());
      const PreparedScenario& sc = env.scenario();
      std::mt19937 rng(11);
      std::uniform_real_distribution<float> x(-0.7f, sc.extent.x() - 0.3f),
          y(-0.7f, sc.extent.y() - 0.3f), z(-0.7f, sc.extent.z() - 0.3f);
      int mismatches = 0, blocked = 0;
      constexpr int kPoints = 100000;
      for (int k = 0; k < kPoints; ++k) {
        const Eigen::Vector3f p(x(rng), y(rng), z(rng));
        const bool want = ReferenceBlocked(sc, p, static_cast<float>(radius));
        mismatches += env.Blocked(p) != want;
        blocked += want;
      }
      EXPECT_EQ(mismatches, 0) << sc.name << " radius " << radius;
      EXPECT_GT(blocked, 0);
      EXPECT_LT(blocked, kPoints);
    }
  }
}

// The static tube's Within (the look-ahead's master check in path mode) against the query it
// stands for, at random points in and around the map, for separations below, at and above the
// radius the tube is exact within (master_separation + 1).
TEST(UavEnvObservation, TubeWithinAnswersAsTheQuery) {
  std::vector<planner::Scenario> maps = Fixtures();
  maps.push_back(City().front());
  auto set = MakeEnvScenarios(maps, Options("path", 0.5, 0.0));
  const float sep = static_cast<float>(EnvOptions{}.master_separation);
  for (size_t i = 0; i < set->size(); ++i) {
    const PreparedScenario& sc = (*set)[i];
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> x(-1.0f, sc.extent.x()), y(-1.0f, sc.extent.y()),
        z(-1.0f, sc.extent.z());
    int mismatches = 0, within = 0;
    for (int k = 0; k < 50000; ++k) {
      const Eigen::Vector3f p(x(rng), y(rng), z(rng));
      for (float r : {0.5f * sep, sep, sep + 0.5f, sep + 1.0f, sep + 3.0f}) {
        const bool want = sc.tube->Query(p).distance < r;
        mismatches += sc.tube->Within(p, r) != want;
        within += want;
      }
    }
    EXPECT_EQ(mismatches, 0) << sc.name;
    EXPECT_GT(within, 0) << sc.name;
  }
}

}  // namespace
}  // namespace wingman::worker
