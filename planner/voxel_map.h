// A 3D voxel occupancy map.
//
// Coordinates: continuous positions are in cell units, with the centre of cell (i, j, k) at the
// point (i, j, k); the map spans [-0.5, n - 0.5] on each axis. z is up; z = 0 is the ground layer.
// Metres = cell units * cell_size. Storage is x-fastest: index = i + nx * (j + ny * k).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace wingman::planner {

class VoxelMap {
 public:
  VoxelMap() = default;
  // Throws std::invalid_argument for non-positive sizes or cell size.
  VoxelMap(int nx, int ny, int nz, double cell_size = 1.0);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  int64_t cells() const { return static_cast<int64_t>(nx_) * ny_ * nz_; }
  double cell_size() const { return cell_size_; }

  int64_t Index(int i, int j, int k) const { return i + static_cast<int64_t>(nx_) * (j + static_cast<int64_t>(ny_) * k); }
  bool InBounds(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx_ && j < ny_ && k < nz_;
  }
  // A continuous point is inside the map when it lies within [-0.5, n - 0.5] on every axis.
  bool Contains(const Eigen::Vector3d& p) const;

  bool Occupied(int i, int j, int k) const { return occ_[Index(i, j, k)] != 0; }
  // Occupancy of the cell containing p; points outside the map count as occupied.
  bool OccupiedAt(const Eigen::Vector3d& p) const;
  void Set(int i, int j, int k, bool occupied) { occ_[Index(i, j, k)] = occupied ? 1 : 0; }
  // Fills the box of cells [lo, hi] (inclusive, clipped to the map).
  void FillBox(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, bool occupied = true);

  const std::vector<uint8_t>& occupancy() const { return occ_; }
  std::vector<uint8_t>& occupancy() { return occ_; }
  int64_t OccupiedCount() const;

  // The map's diagonal in cell units (d_gmax of thesis eq. 6.6).
  double Diagonal() const;
  // A short description, e.g. "70x70x20 cells of 1 m, 12.3% occupied".
  std::string Describe() const;

 private:
  int nx_ = 0, ny_ = 0, nz_ = 0;
  double cell_size_ = 1.0;
  std::vector<uint8_t> occ_;
};

}  // namespace wingman::planner
