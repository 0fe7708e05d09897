// The scenario generator places the conflict where asked; held-out starts are disjoint from the
// training starts; held-out maps differ; everything is seeded.
#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "planner/path.h"
#include "planner/scenario_generator.h"

namespace wingman::planner {
namespace {

std::set<std::tuple<std::string, int, int, int>> StartCells(const std::vector<Scenario>& v) {
  std::set<std::tuple<std::string, int, int, int>> out;
  for (const auto& s : v) {
    out.insert({s.map_id, static_cast<int>(std::lround(s.start.x())), static_cast<int>(std::lround(s.start.y())),
                static_cast<int>(std::lround(s.start.z()))});
  }
  return out;
}

void CheckScenario(const Scenario& s, const ScenarioOptions& o) {
  ASSERT_TRUE(s.map);
  ASSERT_TRUE(s.clearance);
  ASSERT_EQ(s.masters.size(), 1u);
  const MasterTrack& m = s.masters.front();
  ASSERT_GE(s.slave_path.size(), 10u);
  EXPECT_EQ(s.slave_path.front(), s.start);
  EXPECT_EQ(s.slave_path.back(), s.goal);
  EXPECT_GE(s.start.z(), o.band_min);
  EXPECT_LE(s.start.z(), o.band_max);
  EXPECT_GE(s.goal.z(), o.band_min);
  EXPECT_LE(s.goal.z(), o.band_max);
  EXPECT_GE(s.clearance->Interpolate(s.start), o.endpoint_clearance);
  EXPECT_TRUE(CollisionFree(*s.map, s.slave_path, 0.05));
  EXPECT_TRUE(CollisionFree(*s.map, m.path, 0.05));
  for (size_t i = 1; i < s.slave_path.size(); ++i) EXPECT_LE((s.slave_path[i] - s.slave_path[i - 1]).norm(), 1.0 + 1e-9);
  // The conflict: the closest approach of the paths, within 2 cells, at the asked-for fraction.
  const Approach ap = ClosestApproach(s.slave_path, m.path);
  EXPECT_LE(ap.distance, o.conflict_distance + 1e-9);
  EXPECT_NEAR(ap.arclength_a, s.conflict_arclength, 1e-9);
  EXPECT_LE((ap.point_a - s.conflict_point).norm(), 1e-9);
  const auto [lo, hi] = o.Range(s.place);
  const double frac = s.conflict_arclength / Length(s.slave_path);
  EXPECT_GE(frac, lo) << ToString(s.place);
  EXPECT_LE(frac, hi) << ToString(s.place);
  // Timing: flown at constant speeds, the master is at the conflict when the slave is.
  const double t_conflict = s.conflict_arclength / o.slave_speed;
  const double master_s = m.start_offset + m.speed * t_conflict;
  const auto ms = ArcLengths(m.path);
  const Eigen::Vector3d master_at = PointAt(m.path, ms, master_s);
  EXPECT_LE((master_at - s.conflict_point).norm(), o.conflict_distance + 1e-6);
  EXPECT_NEAR(master_s, ap.arclength_b, 1e-9);
}

TEST(Scenarios, SmallLibraryPlacesConflictsWhereAsked) {
  const ScenarioOptions o = ScenarioOptions::Small();
  ScenarioLibrary lib(o, 1);
  const auto& train = lib.Train();
  ASSERT_EQ(train.size(), 3u * o.train_per_place);
  int per_place[3] = {0, 0, 0};
  for (const auto& s : train) {
    CheckScenario(s, o);
    ++per_place[static_cast<int>(s.place)];
    EXPECT_EQ(s.map_id, "city:seed=1");
    EXPECT_EQ(lib.StartSet(s.map_id, s.map->Index(int(s.start.x()), int(s.start.y()), int(s.start.z()))), ScenarioSet::kTrain);
  }
  for (int c : per_place) EXPECT_EQ(c, o.train_per_place);
}

TEST(Scenarios, HeldOutStartsAreDisjointFromTraining) {
  const ScenarioOptions o = ScenarioOptions::Small();
  ScenarioLibrary lib(o, 1);
  const auto& held = lib.HeldOut();
  ASSERT_EQ(held.size(), static_cast<size_t>(o.held_out));
  for (const auto& s : held) {
    CheckScenario(s, o);
    EXPECT_EQ(lib.StartSet(s.map_id, s.map->Index(int(s.start.x()), int(s.start.y()), int(s.start.z()))), ScenarioSet::kHeldOut);
  }
  const auto a = StartCells(lib.Train()), b = StartCells(held);
  for (const auto& c : b) EXPECT_EQ(a.count(c), 0u);
  // Disjoint by construction: a bigger training set on the same seed never uses a held-out start.
  ScenarioOptions bigger = o;
  bigger.train_per_place = 12;
  bigger.starts_per_setup = 6;
  bigger.places = {"middle"};
  ScenarioLibrary big(bigger, 1);
  for (const auto& c : StartCells(big.Train())) EXPECT_EQ(b.count(c), 0u);
}

// The thesis' test: new starts on the training setups (master path and slave goal). More held-out
// starts than training ones visit the training setups in turn, and never draw a setup of their own.
TEST(Scenarios, HeldOutStartsFlyTheTrainingSetups) {
  ScenarioOptions o = ScenarioOptions::Small();
  o.train_per_place = 6;   // two setups per place
  o.starts_per_setup = 3;
  o.held_out = 24;         // 8 per place: three passes over the two setups
  ScenarioLibrary lib(o, 1);
  const auto& held = lib.HeldOut();
  ASSERT_EQ(held.size(), 24u);
  using Key = std::tuple<int, double, double, double, double, double>;  // place, goal, master start
  auto key = [](const Scenario& s) {
    const auto& m = s.masters.front().path.front();
    return Key{static_cast<int>(s.place), s.goal.x(), s.goal.y(), s.goal.z(), m.x(), m.y()};
  };
  std::set<Key> train_setups, held_setups;
  for (const auto& s : lib.Train()) train_setups.insert(key(s));
  for (const auto& s : held) held_setups.insert(key(s));
  EXPECT_GE(train_setups.size(), 6u);  // a setup may give fewer starts than asked: then one more
  EXPECT_EQ(held_setups, train_setups);
  // No start repeats, though the passes revisit the same setups.
  std::set<std::tuple<double, double, double, double, double, double>> starts;
  for (const auto& s : held) starts.insert({s.start.x(), s.start.y(), s.start.z(), s.goal.x(), s.goal.y(), s.goal.z()});
  EXPECT_EQ(starts.size(), held.size());
}

// More held-out starts than the training setups have start cells for: an error, unless held_out
// is an upper bound (held_out_at_most), which then takes every held-out cell of the setups: the
// same set as a held_out just above it, each start once, none of them a training start.
TEST(Scenarios, HeldOutAtMostTakesEveryHeldOutCellOfTheSetups) {
  ScenarioOptions o = ScenarioOptions::Small();
  o.places = {"middle"};
  o.train_per_place = 3;   // one setup
  o.starts_per_setup = 3;
  o.max_attempts = 200;
  o.held_out = 100000;
  EXPECT_THROW(ScenarioLibrary(o, 1).HeldOut(), ScenarioError);
  o.held_out_at_most = true;
  ScenarioLibrary lib(o, 1);
  const auto& held = lib.HeldOut();
  ASSERT_GT(held.size(), 0u);
  ASSERT_LT(held.size(), 100000u);
  const auto cells = StartCells(held);
  EXPECT_EQ(cells.size(), held.size());
  for (const auto& c : StartCells(lib.Train())) EXPECT_EQ(cells.count(c), 0u);
  for (const auto& s : held) CheckScenario(s, o);
  // Asked for exactly that many, the error-raising mode finds the same starts.
  ScenarioOptions exact = o;
  exact.held_out_at_most = false;
  exact.held_out = static_cast<int>(held.size());
  ScenarioLibrary same(exact, 1);
  EXPECT_EQ(StartCells(same.HeldOut()), cells);
}

TEST(Scenarios, EvenlySpreadCoversTheWholeList) {
  std::vector<Scenario> list(10);
  for (int i = 0; i < 10; ++i) list[i].conflict_arclength = i;
  auto picked = [](const std::vector<Scenario>& v) {
    std::vector<double> out;
    for (const auto& s : v) out.push_back(s.conflict_arclength);
    return out;
  };
  EXPECT_EQ(picked(EvenlySpread(list, 3)), (std::vector<double>{0, 3, 6}));
  EXPECT_EQ(picked(EvenlySpread(list, 4)), (std::vector<double>{0, 2, 5, 7}));
  EXPECT_EQ(picked(EvenlySpread(list, 10)).size(), 10u);
  EXPECT_EQ(picked(EvenlySpread(list, 1000)).size(), 10u);
  EXPECT_TRUE(EvenlySpread(list, 0).empty());
}

TEST(Scenarios, HeldOutMapsAreOtherCities) {
  const ScenarioOptions o = ScenarioOptions::Small();
  ScenarioLibrary lib(o, 1);
  const auto& maps = lib.HeldOutMaps();
  ASSERT_EQ(maps.size(), 3u * o.held_out_map_per_place * o.held_out_maps.size());
  for (const auto& s : maps) {
    CheckScenario(s, o);
    EXPECT_EQ(std::count(o.train_maps.begin(), o.train_maps.end(), s.map_id), 0);
    EXPECT_NE(s.map->occupancy(), lib.Train().front().map->occupancy());
  }
}

TEST(Scenarios, SeededAndDeterministic) {
  const ScenarioOptions o = ScenarioOptions::Small();
  ScenarioLibrary a(o, 7), b(o, 7), c(o, 8);
  ASSERT_EQ(a.Train().size(), b.Train().size());
  bool differs = false;
  for (size_t i = 0; i < a.Train().size(); ++i) {
    EXPECT_EQ(a.Train()[i].start, b.Train()[i].start);
    EXPECT_EQ(a.Train()[i].goal, b.Train()[i].goal);
    EXPECT_EQ(a.Train()[i].slave_path, b.Train()[i].slave_path);
    differs |= a.Train()[i].start != c.Train()[i].start;
  }
  EXPECT_TRUE(differs);
}

TEST(Scenarios, EachPlaceOnRequest) {
  ScenarioOptions o = ScenarioOptions::Small();
  for (ConflictPlace place : {ConflictPlace::kNearStart, ConflictPlace::kMiddle, ConflictPlace::kNearGoal}) {
    const auto v = GenerateScenarios("city:seed=2", place, 4, o, 3);
    ASSERT_EQ(v.size(), 4u);
    for (const auto& s : v) {
      EXPECT_EQ(s.place, place);
      CheckScenario(s, o);
    }
  }
}

TEST(Scenarios, OptionsAreValidated) {
  ScenarioOptions o;
  o.places = {"somewhere"};
  EXPECT_THROW(ScenarioLibrary(o, 1), std::invalid_argument);
  o = ScenarioOptions{};
  o.middle = {0.6, 0.4};
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  ConflictPlace p;
  EXPECT_TRUE(ParseConflictPlace("near-goal", &p));
  EXPECT_EQ(p, ConflictPlace::kNearGoal);
  EXPECT_STREQ(ToString(ConflictPlace::kNearStart), "near-start");
  EXPECT_FALSE(ParseConflictPlace("neargoal", &p));
}

TEST(Scenarios, ClearanceFieldInterpolates) {
  ScalarField f;
  f.nx = 2;
  f.ny = 2;
  f.nz = 2;
  f.values = {0, 1, 2, 3, 4, 5, 6, 7};  // value = i + 2j + 4k
  EXPECT_DOUBLE_EQ(f.Interpolate(Eigen::Vector3d(0.5, 0.5, 0.5)), 3.5);
  EXPECT_DOUBLE_EQ(f.Interpolate(Eigen::Vector3d(0.25, 1, 0)), 2.25);
  EXPECT_DOUBLE_EQ(f.Interpolate(Eigen::Vector3d(-3, -3, 9)), 4.0) << "clamped to the border";
}

}  // namespace
}  // namespace wingman::planner
