#include "dashboard/world.h"

#include <stdexcept>
#include <string>

namespace wingman::dashboard {

World WorldFromOccupancy(int nx, int ny, int nz, double cell_size,
                         const std::vector<uint8_t>& occupancy, bool ground) {
  if (nx <= 0 || ny <= 0 || nz <= 0 ||
      occupancy.size() != static_cast<size_t>(nx) * ny * nz) {
    throw std::invalid_argument("world: occupancy of " + std::to_string(occupancy.size()) +
                                " cells does not match " + std::to_string(nx) + "x" +
                                std::to_string(ny) + "x" + std::to_string(nz));
  }
  World w;
  w.nx = nx, w.ny = ny, w.nz = nz;
  w.cell_size = cell_size;
  const int k0 = ground ? 1 : 0;
  // Column heights: one past the highest occupied cell above the ground (0: free column).
  std::vector<int> h(static_cast<size_t>(nx) * ny, 0);  // [ny, nx]
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      for (int k = nz - 1; k >= k0; --k) {
        if (occupancy[i + static_cast<size_t>(nx) * (j + static_cast<size_t>(ny) * k)]) {
          h[i + static_cast<size_t>(nx) * j] = k + 1;
          break;
        }
      }
    }
  }
  // Greedy rectangles of equal height: extend along x, then along y while the whole row matches.
  std::vector<uint8_t> used(h.size(), 0);
  auto at = [&](int i, int j) { return static_cast<size_t>(i) + static_cast<size_t>(nx) * j; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int height = h[at(i, j)];
      if (height == 0 || used[at(i, j)]) continue;
      int i1 = i;
      while (i1 + 1 < nx && h[at(i1 + 1, j)] == height && !used[at(i1 + 1, j)]) ++i1;
      int j1 = j;
      for (bool grow = true; grow && j1 + 1 < ny;) {
        for (int x = i; x <= i1; ++x) {
          if (h[at(x, j1 + 1)] != height || used[at(x, j1 + 1)]) grow = false;
        }
        if (grow) ++j1;
      }
      for (int y = j; y <= j1; ++y) {
        for (int x = i; x <= i1; ++x) used[at(x, y)] = 1;
      }
      w.buildings.push_back({i - 0.5, j - 0.5, k0 - 0.5, i1 + 0.5, j1 + 0.5, height - 0.5});
    }
  }
  return w;
}

}  // namespace wingman::dashboard
