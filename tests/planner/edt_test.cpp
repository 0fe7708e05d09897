#include "planner/edt.h"

#include <gtest/gtest.h>

#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/random.h"

namespace wingman::planner {
namespace {

// Random occupancy grids of the given size ranges (seeds first..last), the EDT against brute force.
void ExpectExactOnRandomGrids(uint64_t first, uint64_t last, int max_x, int max_y, int min_z,
                              int max_z, double max_density) {
  for (uint64_t seed = first; seed <= last; ++seed) {
    Rng rng(seed);
    const int nx = rng.Int(1, max_x), ny = rng.Int(1, max_y), nz = rng.Int(min_z, max_z);
    VoxelMap map(nx, ny, nz);
    const double p = rng.Uniform(0.005, max_density);
    for (auto& v : map.occupancy()) v = rng.Bernoulli(p) ? 1 : 0;
    map.Set(rng.Int(0, nx - 1), rng.Int(0, ny - 1), rng.Int(0, nz - 1), true);
    const ScalarField fast = ClearanceEdt(map), slow = ClearanceBruteForce(map);
    ASSERT_EQ(fast.values.size(), slow.values.size());
    for (size_t c = 0; c < fast.values.size(); ++c) {
      ASSERT_NEAR(fast.values[c], slow.values[c], 1e-5) << "seed " << seed << " cell " << c;
    }
  }
}

TEST(Edt, ExactAgainstBruteForce) { ExpectExactOnRandomGrids(1, 8, 23, 19, 1, 11, 0.3); }

// Past 128 levels (z) and 192 rows (y) the passes are the lower envelope of parabolas, up to
// them the direct minimum over the line in tiles of 512 columns (edt.cpp kDirectZ, kDirectY,
// kDirectTile): both exact, also across several tiles and a partial last one.
TEST(Edt, TallGridsUseTheEnvelopeExactlyToo) {
  ExpectExactOnRandomGrids(11, 13, 9, 8, 129, 140, 0.1);
  // The same for the y pass: 200 rows (kDirectY 192).
  Rng rng(7);
  VoxelMap map(6, 200, 5);
  for (auto& v : map.occupancy()) v = rng.Bernoulli(0.02) ? 1 : 0;
  map.Set(2, 60, 1, true);
  const ScalarField fast = ClearanceEdt(map), slow = ClearanceBruteForce(map);
  for (size_t c = 0; c < fast.values.size(); ++c) ASSERT_NEAR(fast.values[c], slow.values[c], 1e-5) << c;
}

TEST(Edt, DirectZPassIsExactAcrossTiles) {
  ExpectExactOnRandomGrids(21, 23, 37, 31, 33, 90, 0.01);
  // 41 x 29 = 1189 columns: two whole tiles and a partial one; sparse obstacles, so that long
  // stretches of z decide the minimum.
  Rng rng(5);
  VoxelMap map(41, 29, 70);
  for (auto& v : map.occupancy()) v = rng.Bernoulli(0.002) ? 1 : 0;
  map.Set(3, 4, 0, true);
  const ScalarField fast = ClearanceEdt(map), slow = ClearanceBruteForce(map);
  for (size_t c = 0; c < fast.values.size(); ++c) ASSERT_NEAR(fast.values[c], slow.values[c], 1e-5) << c;
}

TEST(Edt, CityAgainstBruteForce) {
  CityOptions o;
  o.nx = 30;
  o.ny = 26;
  o.nz = 10;
  const VoxelMap map = GenerateCity(o, 3);
  const ScalarField fast = ClearanceEdt(map), slow = ClearanceBruteForce(map);
  for (size_t c = 0; c < fast.values.size(); ++c) ASSERT_NEAR(fast.values[c], slow.values[c], 1e-5);
}

TEST(Edt, EmptyMapHasNoObstacle) {
  VoxelMap map(5, 4, 3);
  for (float v : ClearanceEdt(map).values) EXPECT_EQ(v, kNoObstacleClearance);
}

TEST(Edt, MarchedFirstWaveApproximatesTheExactOne) {
  auto map = std::make_shared<const VoxelMap>(GenerateCity(CityOptions{}, 1));
  Fm2Options fo;
  fo.first_wave = "fmm";
  Fm2Planner marched(fo), exact;
  ASSERT_TRUE(marched.SetMap(map).ok());
  ASSERT_TRUE(exact.SetMap(map).ok());
  const auto& a = marched.clearance()->values;
  const auto& b = exact.clearance()->values;
  // The marched front is first order: it errs by up to ~42% next to concave corners (where it
  // treats two obstacle faces as one plane front: 1/sqrt(2) instead of 1) and is 0.21 cells off on
  // average on the default city: one more reason the exact EDT is the default first wave.
  double worst = 0, sum = 0;
  int n = 0;
  for (size_t c = 0; c < a.size(); ++c) {
    if (b[c] == 0) {
      EXPECT_EQ(a[c], 0.0f);
      continue;
    }
    worst = std::max(worst, std::fabs(a[c] - b[c]) / double(b[c]));
    sum += std::fabs(a[c] - b[c]);
    ++n;
  }
  EXPECT_LE(worst, 0.45);
  EXPECT_LE(sum / n, 0.3) << "mean absolute error, cells";
}

}  // namespace
}  // namespace wingman::planner
