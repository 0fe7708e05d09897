// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012, "Distance transforms of
// sampled functions"): for every cell, the distance from its centre to the nearest occupied cell
// centre, in cells, in O(n) time (three separable 1D passes of lower envelopes of parabolas).
// This is FM²'s first wave done exactly (the marching front only approximates it).
#pragma once

#include <cstdint>
#include <vector>

#include "planner/scenario.h"
#include "planner/voxel_map.h"

namespace wingman::planner {

// Scratch memory of SquaredEdt3d, kept by a caller that transforms many grids (Fm2Planner), so
// that no pass allocates (and faults in) a grid-sized buffer per call.
struct EdtWorkspace {
  std::vector<float> planes;             // the direct passes: one tile of columns, every level
  std::vector<uint8_t> empty;            // the direct passes: the tile's levels that are all +inf
  std::vector<float> tile_in, tile_out;  // kTile strided lines, each contiguous
  std::vector<float> z, g, inv;          // the envelope: boundaries, heights, 1 / (2k)
  std::vector<int> v;                    // the envelope: apexes
};

// Squared distances (cells²) of a 3D grid where `occupied` is non-zero; cells with no occupied
// cell at all get +infinity. `out` is resized to nx*ny*nz (x fastest).
void SquaredEdt3d(const uint8_t* occupied, int nx, int ny, int nz, std::vector<float>* out);
void SquaredEdt3d(const uint8_t* occupied, int nx, int ny, int nz, std::vector<float>* out, EdtWorkspace* work);

// The clearance field: the distance (cells) to the nearest occupied cell centre, 0 inside
// obstacles. A map without obstacles gets kNoObstacleClearance everywhere.
inline constexpr float kNoObstacleClearance = 1e6f;
ScalarField ClearanceEdt(const VoxelMap& map);

// Brute force reference (O(n * obstacles)), for tests.
ScalarField ClearanceBruteForce(const VoxelMap& map);

}  // namespace wingman::planner
