// The world the page draws, from a voxel occupancy grid (planner/voxel_map.h layout: x fastest,
// z up, cell (i, j, k) centred at (i, j, k)). Buildings are drawn as boxes: each column's height is
// its highest occupied cell, and runs of equal height are merged greedily into rectangles (a city
// of a few hundred buildings becomes a few hundred boxes, not 100 000 voxels). Overhangs are
// drawn filled down to the ground: the view is for reading a run, not for collision checks.
#pragma once

#include <cstdint>
#include <vector>

#include "dashboard/run_model.h"

namespace wingman::dashboard {

// `ground`: the z = 0 layer is the ground, not a building (drawn as the floor).
// Throws std::invalid_argument if occupancy.size() != nx * ny * nz.
World WorldFromOccupancy(int nx, int ny, int nz, double cell_size,
                         const std::vector<uint8_t>& occupancy, bool ground);

}  // namespace wingman::dashboard
