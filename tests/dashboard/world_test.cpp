#include "dashboard/world.h"

#include <gtest/gtest.h>

#include <random>

namespace wingman::dashboard {
namespace {

// Rasterises the boxes back into column heights.
std::vector<int> Heights(const World& w) {
  std::vector<int> h(static_cast<size_t>(w.nx) * w.ny, 0);
  for (const auto& b : w.buildings) {
    for (int j = static_cast<int>(b.y0 + 0.5); j < static_cast<int>(b.y1 + 0.5); ++j) {
      for (int i = static_cast<int>(b.x0 + 0.5); i < static_cast<int>(b.x1 + 0.5); ++i) {
        EXPECT_EQ(h[i + w.nx * j], 0) << "boxes overlap at " << i << "," << j;
        h[i + w.nx * j] = static_cast<int>(b.z1 + 0.5);
      }
    }
  }
  return h;
}

TEST(World, BoxesCoverExactlyTheOccupiedColumns) {
  const int nx = 23, ny = 17, nz = 9;
  std::vector<uint8_t> occ(static_cast<size_t>(nx) * ny * nz, 0);
  auto set = [&](int i, int j, int k) { occ[i + nx * (j + ny * k)] = 1; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) set(i, j, 0);  // ground
  }
  std::mt19937 rng(7);
  std::vector<int> want(static_cast<size_t>(nx) * ny, 0);
  for (int b = 0; b < 12; ++b) {  // random overlapping buildings
    const int i0 = rng() % nx, j0 = rng() % ny, w = 1 + rng() % 5, d = 1 + rng() % 5;
    const int top = 1 + rng() % (nz - 1);
    for (int j = j0; j < std::min(ny, j0 + d); ++j) {
      for (int i = i0; i < std::min(nx, i0 + w); ++i) {
        for (int k = 1; k <= top; ++k) set(i, j, k);
        want[i + nx * j] = std::max(want[i + nx * j], top + 1);
      }
    }
  }
  const World world = WorldFromOccupancy(nx, ny, nz, 2.0, occ, /*ground=*/true);
  EXPECT_EQ(world.cell_size, 2.0);
  EXPECT_EQ(Heights(world), want);
  for (const auto& b : world.buildings) EXPECT_DOUBLE_EQ(b.z0, 0.5);  // standing on the ground
  // Merging matters: far fewer boxes than occupied columns.
  size_t columns = 0;
  for (int v : want) columns += v > 0;
  EXPECT_LT(world.buildings.size(), columns);
}

TEST(World, GroundOnlyMapHasNoBuildingsAndBadSizesThrow) {
  std::vector<uint8_t> occ(4 * 4 * 3, 0);
  for (int c = 0; c < 16; ++c) occ[c] = 1;
  EXPECT_TRUE(WorldFromOccupancy(4, 4, 3, 1.0, occ, true).buildings.empty());
  EXPECT_EQ(WorldFromOccupancy(4, 4, 3, 1.0, occ, false).buildings.size(), 1u);
  EXPECT_THROW(WorldFromOccupancy(4, 4, 2, 1.0, occ, true), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::dashboard
