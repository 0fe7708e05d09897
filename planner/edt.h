// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012, "Distance transforms of
// sampled functions"): for every cell, the distance from its centre to the nearest occupied cell
// centre, in cells, in O(n) time (three separable 1D passes of lower envelopes of parabolas).
// This is FM²'s first wave done exactly (the marching front only approximates it).
#pragma once

#include <vector>

#include "planner/scenario.h"
#include "planner/voxel_map.h"

namespace wingman::planner {

// Squared distances (cells²) of a 3D grid where `occupied` is non-zero; cells with no occupied
// cell at all get +infinity. `out` is resized to nx*ny*nz (x fastest).
void SquaredEdt3d(const uint8_t* occupied, int nx, int ny, int nz, std::vector<float>* out);

// The clearance field: the distance (cells) to the nearest occupied cell centre, 0 inside
// obstacles. A map without obstacles gets kNoObstacleClearance everywhere.
inline constexpr float kNoObstacleClearance = 1e6f;
ScalarField ClearanceEdt(const VoxelMap& map);

// Brute force reference (O(n * obstacles)), for tests.
ScalarField ClearanceBruteForce(const VoxelMap& map);

}  // namespace wingman::planner
