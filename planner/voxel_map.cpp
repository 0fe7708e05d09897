#include "planner/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace wingman::planner {

VoxelMap::VoxelMap(int nx, int ny, int nz, double cell_size)
    : nx_(nx), ny_(ny), nz_(nz), cell_size_(cell_size) {
  if (nx <= 0 || ny <= 0 || nz <= 0) {
    throw std::invalid_argument("VoxelMap: sizes must be positive, got " + std::to_string(nx) + "x" +
                                std::to_string(ny) + "x" + std::to_string(nz));
  }
  if (!(cell_size > 0.0) || !std::isfinite(cell_size)) {
    throw std::invalid_argument("VoxelMap: cell size must be positive, got " + std::to_string(cell_size));
  }
  occ_.assign(static_cast<size_t>(cells()), 0);
}

bool VoxelMap::Contains(const Eigen::Vector3d& p) const {
  return p.x() >= -0.5 && p.y() >= -0.5 && p.z() >= -0.5 && p.x() <= nx_ - 0.5 &&
         p.y() <= ny_ - 0.5 && p.z() <= nz_ - 0.5;
}

bool VoxelMap::OccupiedAt(const Eigen::Vector3d& p) const {
  if (!Contains(p)) return true;
  const int i = std::clamp(static_cast<int>(std::floor(p.x() + 0.5)), 0, nx_ - 1);
  const int j = std::clamp(static_cast<int>(std::floor(p.y() + 0.5)), 0, ny_ - 1);
  const int k = std::clamp(static_cast<int>(std::floor(p.z() + 0.5)), 0, nz_ - 1);
  return Occupied(i, j, k);
}

void VoxelMap::FillBox(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, bool occupied) {
  const int i0 = std::max(lo.x(), 0), i1 = std::min(hi.x(), nx_ - 1);
  const int j0 = std::max(lo.y(), 0), j1 = std::min(hi.y(), ny_ - 1);
  const int k0 = std::max(lo.z(), 0), k1 = std::min(hi.z(), nz_ - 1);
  const uint8_t v = occupied ? 1 : 0;
  for (int k = k0; k <= k1; ++k)
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) occ_[Index(i, j, k)] = v;
}

int64_t VoxelMap::OccupiedCount() const {
  int64_t n = 0;
  for (uint8_t v : occ_) n += v != 0;
  return n;
}

double VoxelMap::Diagonal() const {
  return std::sqrt(static_cast<double>(nx_) * nx_ + static_cast<double>(ny_) * ny_ +
                   static_cast<double>(nz_) * nz_);
}

std::string VoxelMap::Describe() const {
  char buf[160];
  const double pct = cells() > 0 ? 100.0 * OccupiedCount() / static_cast<double>(cells()) : 0.0;
  std::snprintf(buf, sizeof buf, "%dx%dx%d cells of %g m, %.1f%% occupied", nx_, ny_, nz_, cell_size_, pct);
  return buf;
}

}  // namespace wingman::planner
