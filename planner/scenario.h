// A training or test scenario (thesis section 6.2): one map, the master UAV(s) on fixed FM²
// paths, and the slave UAV's start, goal and its FM²-planned, Ceres-smoothed global path, whose
// conflict with a master lies near the start, in the middle or near the goal.
// All positions are continuous cell coordinates (see voxel_map.h).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "planner/voxel_map.h"

namespace wingman::planner {

enum class ConflictPlace { kNearStart, kMiddle, kNearGoal };
const char* ToString(ConflictPlace place);                 // "near-start" | "middle" | "near-goal"
bool ParseConflictPlace(const std::string& text, ConflictPlace* place);

// A dense scalar field over the map's cells (same indexing as VoxelMap), with trilinear
// interpolation at continuous points. Used for the clearance (distance to the nearest obstacle,
// in cells) so that collision checks are O(1) look-ups.
struct ScalarField {
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> values;
  float At(int i, int j, int k) const { return values[i + static_cast<int64_t>(nx) * (j + static_cast<int64_t>(ny) * k)]; }
  // Trilinear interpolation; points outside are clamped to the border cells.
  double Interpolate(const Eigen::Vector3d& p) const;
};

using Path = std::vector<Eigen::Vector3d>;

struct MasterTrack {
  Path path;                  // the master's FM² path, points about one cell apart
  double speed = 1.0;         // cells per step along the path (dynamic mode)
  double start_offset = 0.0;  // arc length (cells) the master has flown at the slave's step 0
};

struct Scenario {
  std::shared_ptr<const VoxelMap> map;
  std::shared_ptr<const ScalarField> clearance;  // distance to the nearest building, cells
  std::string map_id;                            // e.g. "city:seed=1"
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  Path slave_path;                               // smoothed FM² global path, start -> goal
  std::vector<MasterTrack> masters;              // at least one
  ConflictPlace place = ConflictPlace::kMiddle;
  Eigen::Vector3d conflict_point = Eigen::Vector3d::Zero();  // where the paths come closest
  double conflict_arclength = 0.0;               // along slave_path, cells
  Path slave_raw_path;                           // the FM² path before smoothing (descent points)
};

// `count` scenarios spread evenly over the list (every size/count-th: i * size / count for i <
// count), so that an evaluation shorter than its set still covers every place and map of it; the
// whole list when count >= its size.
std::vector<Scenario> EvenlySpread(const std::vector<Scenario>& scenarios, int64_t count);

}  // namespace wingman::planner
