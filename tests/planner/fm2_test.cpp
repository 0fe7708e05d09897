// FM²: collision-free paths under dense sampling with a stated minimum clearance on fixture maps,
// the success rate over 100 random start/goal pairs (OMPL-style), statuses, caching.
#include <gtest/gtest.h>

#include <cstring>

#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/path.h"
#include "planner/random.h"

namespace wingman::planner {
namespace {

const std::string kMaps = WINGMAN_TEST_MAPS;

// A random free cell centre with at least `clearance` cells to the nearest obstacle cell centre.
Eigen::Vector3d RandomFree(const VoxelMap& map, const ScalarField& c, Rng& rng, double clearance) {
  for (int t = 0; t < 100000; ++t) {
    const int i = rng.Int(0, map.nx() - 1), j = rng.Int(0, map.ny() - 1), k = rng.Int(0, map.nz() - 1);
    if (!map.Occupied(i, j, k) && c.At(i, j, k) >= clearance) return Eigen::Vector3d(i, j, k);
  }
  ADD_FAILURE() << "no free cell";
  return Eigen::Vector3d::Zero();
}

// Stated: FM² paths between cells of clearance >= 1.5 are collision-free under sampling every
// 0.05 cells and keep an interpolated clearance >= 1.0 cell (cell-centre distance, i.e. at least
// half a cell of free space to every obstacle face); at least 99 of 100 random pairs succeed.
void CheckRandomPairs(const std::string& spec, uint64_t seed, int min_successes) {
  SCOPED_TRACE(spec);
  auto map = std::make_shared<const VoxelMap>(LoadMap(spec));
  Fm2Planner planner;
  ASSERT_TRUE(planner.SetMap(map).ok());
  Rng rng(seed);
  int success = 0;
  double worst_clearance = 1e9;
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector3d s = RandomFree(*map, *planner.clearance(), rng, 1.5);
    const Eigen::Vector3d g = RandomFree(*map, *planner.clearance(), rng, 1.5);
    const PlanResult r = planner.Plan(s, g);
    if (!r.summary.ok()) {
      ADD_FAILURE() << "pair " << n << ": " << r.summary.message;
      continue;
    }
    EXPECT_EQ(r.path.front(), s);
    EXPECT_EQ(r.path.back(), g);
    const bool free = CollisionFree(*map, r.path, 0.05);
    const double clear = MinClearance(*planner.clearance(), r.path, 0.05);
    EXPECT_TRUE(free) << "pair " << n;
    EXPECT_GE(clear, 1.0) << "pair " << n;
    worst_clearance = std::min(worst_clearance, clear);
    // Not absurdly long: at most 3x the straight line plus a detour allowance.
    EXPECT_LE(Length(r.path), 3.0 * (g - s).norm() + 40.0) << "pair " << n;
    success += free && clear >= 1.0;
  }
  EXPECT_GE(success, min_successes);
  ::testing::Test::RecordProperty("worst_clearance", std::to_string(worst_clearance));
}

TEST(Fm2, RandomPairsOnTheCity) { CheckRandomPairs("city:seed=1", 1, 99); }
TEST(Fm2, RandomPairsOnAnotherCity) { CheckRandomPairs("city:seed=7", 2, 99); }
TEST(Fm2, RandomPairsOnTheWallsFixture) { CheckRandomPairs("boxes:" + kMaps + "/walls.yaml", 3, 99); }
TEST(Fm2, RandomPairsOnTheTowersFixture) { CheckRandomPairs("boxes:" + kMaps + "/towers.json", 4, 99); }

TEST(Fm2, GoesThroughTheGapOrOverTheWall) {
  auto map = std::make_shared<const VoxelMap>(LoadMap("boxes:" + kMaps + "/walls.yaml"));
  Fm2Planner planner;
  ASSERT_TRUE(planner.SetMap(map).ok());
  const PlanResult r = planner.Plan(Eigen::Vector3d(3, 10, 4), Eigen::Vector3d(15, 10, 4));
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  EXPECT_TRUE(CollisionFree(*map, r.path, 0.02));
  // The wall x = 10..11 spans y = 0..21 up to z = 8: the path crosses x = 10.5 in the gap or above.
  bool crossed = false;
  for (size_t i = 1; i < r.path.size(); ++i) {
    if ((r.path[i - 1].x() - 10.5) * (r.path[i].x() - 10.5) <= 0) {
      crossed = true;
      EXPECT_TRUE(r.path[i].y() > 21.5 || r.path[i].z() > 8.5);
    }
  }
  EXPECT_TRUE(crossed);
}

TEST(Fm2, Statuses) {
  auto map = std::make_shared<VoxelMap>(LoadMap("boxes:" + kMaps + "/walls.yaml"));
  // Seal a room: x 33..38, y 24..28, z 1..4 inside walls.
  map->FillBox({32, 23, 1}, {39, 29, 5});
  map->FillBox({33, 24, 1}, {38, 28, 4}, false);
  Fm2Planner planner;
  EXPECT_EQ(planner.Plan(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 2, 2)).summary.status, PlanStatus::kNoMap);
  ASSERT_TRUE(planner.SetMap(map).ok());
  const Eigen::Vector3d free_a(3, 10, 4), free_b(15, 10, 4);
  EXPECT_EQ(planner.Plan(Eigen::Vector3d(10, 5, 3), free_b).summary.status, PlanStatus::kStartInObstacle);
  EXPECT_EQ(planner.Plan(Eigen::Vector3d(-3, 5, 3), free_b).summary.status, PlanStatus::kStartOutsideMap);
  EXPECT_EQ(planner.Plan(free_a, Eigen::Vector3d(11, 5, 3)).summary.status, PlanStatus::kGoalInObstacle);
  EXPECT_EQ(planner.Plan(free_a, Eigen::Vector3d(5, 5, 12.6)).summary.status, PlanStatus::kGoalOutsideMap);
  const PlanResult u = planner.Plan(free_a, Eigen::Vector3d(35, 26, 2));
  EXPECT_EQ(u.summary.status, PlanStatus::kUnreachable);
  EXPECT_NE(u.summary.message.find("cannot be reached"), std::string::npos);
  EXPECT_STREQ(ToString(PlanStatus::kUnreachable), "unreachable");
  // Deadline: a big city, a deadline far below one wave.
  Fm2Options o;
  o.marching.deadline_ms = 1e-3;
  Fm2Planner slow(o);
  ASSERT_TRUE(slow.SetMap(std::make_shared<const VoxelMap>(LoadMap("city:seed=1,nx=200,ny=200,nz=40"))).ok());
  const PlanResult d = slow.Plan(Eigen::Vector3d(1, 1, 30), Eigen::Vector3d(190, 190, 30));
  EXPECT_EQ(d.summary.status, PlanStatus::kDeadlineExceeded) << d.summary.message;
  Fm2Options bad;
  bad.step = 0;
  Fm2Planner invalid(bad);
  EXPECT_EQ(invalid.SetMap(map).status, PlanStatus::kInvalidOptions);
}

TEST(Fm2, ArrivalIsCachedPerGoal) {
  auto map = std::make_shared<const VoxelMap>(LoadMap("city:seed=1"));
  Fm2Planner planner;
  const PlanSummary m = planner.SetMap(map);
  ASSERT_TRUE(m.ok());
  EXPECT_GT(m.velocity_ms, 0.0);
  Rng rng(5);
  const Eigen::Vector3d goal = RandomFree(*map, *planner.clearance(), rng, 2.0);
  const PlanResult first = planner.Plan(RandomFree(*map, *planner.clearance(), rng, 2.0), goal);
  ASSERT_TRUE(first.summary.ok());
  EXPECT_GT(first.summary.arrival_ms, 0.0);
  std::vector<float> before;
  planner.ExportArrival(&before);
  for (int n = 0; n < 20; ++n) {
    const PlanResult r = planner.Plan(RandomFree(*map, *planner.clearance(), rng, 2.0), goal);
    ASSERT_TRUE(r.summary.ok());
    EXPECT_EQ(r.summary.arrival_ms, 0.0) << "the second wave is not recomputed for the same goal";
  }
  std::vector<float> after;
  planner.ExportArrival(&after);
  EXPECT_EQ(before, after);
  EXPECT_TRUE(planner.has_goal());
  // A new goal recomputes it.
  const PlanResult other = planner.Plan(goal, RandomFree(*map, *planner.clearance(), rng, 2.0));
  ASSERT_TRUE(other.summary.ok());
  EXPECT_GT(other.summary.arrival_ms, 0.0);
}

TEST(Fm2, VelocityMapIsSaturatedClearance) {
  auto map = std::make_shared<const VoxelMap>(LoadMap("city:seed=2"));
  Fm2Options o;
  o.saturation = 3.0;
  Fm2Planner planner(o);
  ASSERT_TRUE(planner.SetMap(map).ok());
  const auto& w = planner.velocity();
  const auto& c = planner.clearance()->values;
  for (size_t i = 0; i < w.size(); ++i) {
    if (map->occupancy()[i]) {
      EXPECT_EQ(w[i], 0.0f);
    } else {
      EXPECT_NEAR(w[i], std::max(std::min(c[i], 3.0f) / 3.0f, 0.01f), 1e-6);
    }
  }
}

TEST(Fm2, SecondOrderAndMarchedFirstWaveAlsoPlan) {
  auto map = std::make_shared<const VoxelMap>(LoadMap("city:seed=3"));
  for (int variant = 0; variant < 3; ++variant) {
    Fm2Options o;
    if (variant == 1) o.marching.order = 2;
    if (variant == 2) o.first_wave = "fmm";
    if (variant == 0) o.marching.queue = "heap";
    Fm2Planner planner(o);
    ASSERT_TRUE(planner.SetMap(map).ok());
    Rng rng(9);
    for (int n = 0; n < 10; ++n) {
      const PlanResult r = planner.Plan(RandomFree(*map, *planner.clearance(), rng, 1.5),
                                        RandomFree(*map, *planner.clearance(), rng, 1.5));
      ASSERT_TRUE(r.summary.ok()) << variant << ": " << r.summary.message;
      EXPECT_TRUE(CollisionFree(*map, r.path, 0.05)) << variant;
    }
  }
}

TEST(Fm2, PathFollowsTheArrivalTimeDownhill) {
  auto map = std::make_shared<const VoxelMap>(LoadMap("city:seed=4"));
  Fm2Planner planner;
  ASSERT_TRUE(planner.SetMap(map).ok());
  Rng rng(3);
  const PlanResult r = planner.Plan(RandomFree(*map, *planner.clearance(), rng, 2.0),
                                    RandomFree(*map, *planner.clearance(), rng, 2.0));
  ASSERT_TRUE(r.summary.ok());
  // T decreases along the path (allowing interpolation noise over single steps).
  for (size_t i = 4; i < r.path.size(); i += 4) {
    EXPECT_LT(planner.ArrivalInterpolated(r.path[i]), planner.ArrivalInterpolated(r.path[i - 4]) + 1e-3);
  }
  // Steps are `step` long (the last may be shorter).
  for (size_t i = 1; i + 1 < r.path.size(); ++i) EXPECT_LE((r.path[i] - r.path[i - 1]).norm(), 0.5 + 1e-9);
}

}  // namespace
}  // namespace wingman::planner

namespace wingman::planner {
namespace {

// Plan pauses the second wave once the start's cells are frozen; the descent completes it where
// it reads further. Paths and arrival times are those of whole waves, bit for bit.
TEST(Fm2, PausedSecondWaveGivesTheSamePathsAndTimes) {
  auto map = std::make_shared<const VoxelMap>(LoadMap("city:seed=4"));
  Fm2Options whole_options;
  whole_options.stop_at_start = false;
  Fm2Planner paused, whole(whole_options);
  ASSERT_TRUE(paused.SetMap(map).ok());
  ASSERT_TRUE(whole.SetMap(map).ok());
  Rng rng(11);
  Eigen::Vector3d goal;
  for (int n = 0; n < 12; ++n) {
    const Eigen::Vector3d start = RandomFree(*map, *paused.clearance(), rng, 2.0);
    // Three starts per goal: the cached, still paused wave serves the second and third.
    if (n % 3 == 0) goal = RandomFree(*map, *paused.clearance(), rng, 2.0);
    const PlanResult a = paused.Plan(start, goal), b = whole.Plan(start, goal);
    ASSERT_EQ(a.summary.status, b.summary.status) << a.summary.message;
    ASSERT_EQ(a.path.size(), b.path.size());
    EXPECT_EQ(std::memcmp(a.path.data(), b.path.data(), a.path.size() * sizeof(a.path[0])), 0) << "plan " << n;
    if (n % 3 != 2) continue;  // (exporting completes the wave)
    std::vector<float> ta, tb;
    paused.ExportArrival(&ta);
    whole.ExportArrival(&tb);
    EXPECT_EQ(std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(float)), 0) << "plan " << n;
  }
}

}  // namespace
}  // namespace wingman::planner
