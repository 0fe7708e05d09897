// Per-scenario precomputation for the environment, done once when a scenario set is built and
// shared (read-only, via shared_ptr) by every environment that flies it. Resets never re-plan:
// the scenarios come planned from the planner; here they only get the tables that make a step
// O(1):
//   - the slave's global path resampled at uniform arc length of its horizontal projection
//     (eq. 6.3 advances the slave along that projection),
//   - each master's path resampled at uniform 3D arc length (dynamic mode: position at a step),
//   - per map: the vertical clearance above and below every cell (sensing observation),
//   - per set of master paths (path mode): the nearest master-path segment of every cell, so that
//     the distance to the master tube is exact with a look-up and three segment distances.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planner/scenario.h"
#include "worker/env_options.h"
#include "worker/field_lookup.h"

namespace wingman::worker {

// A polyline resampled at uniform arc length: At(s) is one index and one linear interpolation.
class ArcTable {
 public:
  ArcTable() = default;
  // horizontal = true parameterises by the arc length of the (x, y) projection (z follows the
  // path); false by the 3D arc length. `max_ds` is the largest table spacing, cells.
  // Throws std::invalid_argument for an empty path.
  ArcTable(const planner::Path& path, bool horizontal, double max_ds);

  float length() const { return length_; }
  int size() const { return n_; }

  // The path point at arc length s (clamped to [0, length]).
  Eigen::Vector3f At(float s) const {
    const float u = std::clamp(s, 0.0f, length_) * inv_ds_;
    const int i = std::min(static_cast<int>(u), n_ - 2);
    const float f = u - static_cast<float>(i);
    const float* a = xyz_.data() + 3 * i;
    return {a[0] + (a[3] - a[0]) * f, a[1] + (a[4] - a[1]) * f, a[2] + (a[5] - a[2]) * f};
  }

 private:
  float length_ = 0.0f;
  float inv_ds_ = 0.0f;
  int n_ = 0;
  std::vector<float> xyz_;  // [n, 3]
};

// Vertical clearance of a map: for each cell the z of the nearest building face (or map
// boundary) straight above and below it. Above(p) / Below(p) are exact for p's column.
class VerticalClearance {
 public:
  explicit VerticalClearance(const planner::VoxelMap& map);
  float Above(const Eigen::Vector3f& p) const {
    return static_cast<float>(ceiling_[Cell(p)]) - 0.5f - p.z();
  }
  float Below(const Eigen::Vector3f& p) const {
    return p.z() - static_cast<float>(floor_[Cell(p)]) - 0.5f;
  }

 private:
  int64_t Cell(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = CellOf(p, nx_, ny_, nz_);
    return c.x() + static_cast<int64_t>(nx_) * (c.y() + static_cast<int64_t>(ny_) * c.z());
  }
  int nx_, ny_, nz_;
  // Cell indices (int16: half the memory of floats, the table is read every step):
  std::vector<int16_t> ceiling_;  // first occupied cell at or above, or nz (its face: - 0.5)
  std::vector<int16_t> floor_;    // last occupied cell at or below, or -1 (its face: + 0.5)
};

// The static tube of one master path: the distance from a point to the path (polyline) and the
// nearest point on it. The cells whose centre lies within exact_radius + sqrt(3)/2 of the path
// keep the segments that can be nearest to a point of the cell (every segment k with
// d_k(c) <= d(c) + sqrt(3): a point is within sqrt(3)/2 of its cell's centre), so a query there
// checks a few segments; a query farther away checks them all. Either way the answer is exact.
// Building it visits only the cells around each segment, so it costs the tube's volume, not the
// map's: one per distinct master path, shared by the scenarios that fly it.
class PathTube {
 public:
  PathTube(const planner::Path& path, int nx, int ny, int nz, float exact_radius);

  struct Nearest {
    float distance;
    Eigen::Vector3f point;
  };
  Nearest Query(const Eigen::Vector3f& p) const;
  Nearest QueryExact(const Eigen::Vector3f& p) const;  // every segment, for tests
  // Query(p).distance < r. For r <= exact_radius - 0.01 a point of the map outside the near
  // cells answers false without a query: it is at least exact_radius from the path (less the
  // float rounding, far below 0.01 cells).
  bool Within(const Eigen::Vector3f& p, float r) const;
  size_t near_cells() const { return cells_.size(); }

 private:
  void Consider(int k, const Eigen::Vector3f& p, float* best, Eigen::Vector3f* best_q) const;
  // p's index in cells_, or kOutside (outside the map) or kFar (its cell is not near).
  static constexpr int64_t kOutside = -1, kFar = -2;
  int64_t NearList(const Eigen::Vector3f& p) const;
  Nearest FromList(int64_t list, const Eigen::Vector3f& p) const;  // the list's nearest segment
  int nx_, ny_, nz_;
  float exact_radius_;
  std::vector<float> ax_, ay_, az_, dx_, dy_, dz_, inv_len2_;  // start point, direction, 1/|d|^2
  std::vector<int64_t> cells_;       // near cells, ascending
  std::vector<int32_t> list_begin_;  // [cells + 1] CSR offsets into candidates_
  std::vector<int32_t> candidates_;  // segment indices
};

// The static master tube (path mode): the nearest point of any of a scenario's master paths.
class MasterPathField {
 public:
  using Nearest = PathTube::Nearest;
  explicit MasterPathField(std::vector<std::shared_ptr<const PathTube>> tubes);
  MasterPathField(const std::vector<const planner::Path*>& paths, int nx, int ny, int nz,
                  float exact_radius);
  Nearest Query(const Eigen::Vector3f& p) const;
  Nearest QueryExact(const Eigen::Vector3f& p) const;  // every segment, for tests
  bool Within(const Eigen::Vector3f& p, float r) const;  // Query(p).distance < r
  const std::vector<std::shared_ptr<const PathTube>>& tubes() const { return tubes_; }

 private:
  std::vector<std::shared_ptr<const PathTube>> tubes_;
};

struct PreparedMaster {
  // The master's path by 3D arc length; shared by the scenarios of a set that fly the same path
  // (the starts of one setup), so a worker keeps one table per master path, not per scenario.
  std::shared_ptr<const ArcTable> track;
  float speed = 1.0f;         // cells per step
  float start_offset = 0.0f;  // arc length flown at the slave's step 0 (after master_timing)
  // Where the master's path comes closest to the slave's path flown straight: its arc length on
  // the master's path and the slave's step there. A master at speed factor k that arrives
  // `late` steps late starts at meet_arclength - k speed (meet_step + late) (master_timing meet).
  float meet_arclength = 0.0f;
  float meet_step = 0.0f;
  bool meet = true;  // master_timing = meet (else start_offset is the scenario's)
  // Position at a slave step: before its start it waits at its first point, after its end it
  // hovers at its last.
  Eigen::Vector3f At(int step) const { return track->At(start_offset + speed * step); }
  // The start offset for a speed factor and a lateness (steps).
  float OffsetFor(float speed_factor, float late) const {
    return meet ? meet_arclength - speed_factor * speed * (meet_step + late) : start_offset;
  }
};

// What the building check (InBuilding, worker/uav_env.cpp) has to look at for the points whose
// nearest cell is a given cell: the point is in a building (kCellOccupied), or its interpolated
// clearance decides (kCellNear), or it is free (kCellFree): the cell is free and the clearance's
// interpolant is at least `radius`, plus a bound on the interpolation's float rounding,
// everywhere in the cell's box (half a cell and CellOf's rounding around its centre, clamped at
// the border as the interpolation clamps). The table gives the same answers as the full check.
enum : uint8_t { kCellFree = 0, kCellNear = 1, kCellOccupied = 2 };
// The table for a field and its map's occupancy (same size, x fastest); a non-finite value makes
// no cell kCellFree.
std::vector<uint8_t> BuildingCells(const FieldView& clearance, const uint8_t* occupancy,
                                   float radius);

enum class Observation { kThesis, kSensing, kLocal };

struct PreparedScenario {
  std::shared_ptr<const planner::Scenario> source;
  std::string name;  // map id, conflict place and index in its set
  ArcTable slave;    // the slave's global path by horizontal arc length
  std::vector<PreparedMaster> masters;
  std::shared_ptr<const VerticalClearance> vertical;
  std::shared_ptr<const MasterPathField> tube;  // path mode or env.path_fraction > 0 only
  FieldView clearance;                          // distance to the nearest building, cells
  const uint8_t* occupancy = nullptr;           // the map's cells, x fastest
  // BuildingCells of `clearance` for env.building_radius, shared per map.
  std::shared_ptr<const std::vector<uint8_t>> building_cells;
  Eigen::Vector3f goal = Eigen::Vector3f::Zero();
  Eigen::Vector3f extent = Eigen::Vector3f::Ones();  // map size (nx, ny, nz), cells
  float d_gmax = 1.0f;                               // map diagonal (eq. 6.6)
  int max_steps = 0;
};

// The scenarios an environment draws from, prepared once. Construction validates the scenarios
// and the options and throws std::invalid_argument naming the scenario and the value.
class EnvScenarios {
 public:
  EnvScenarios(std::vector<planner::Scenario> scenarios, const EnvOptions& options);

  size_t size() const { return scenarios_.size(); }
  const PreparedScenario& operator[](size_t i) const { return scenarios_[i]; }
  const EnvOptions& options() const { return options_; }
  bool dynamic() const { return dynamic_; }  // env.collision = dynamic
  bool has_tubes() const { return tubes_; }  // every scenario has its static tube
  Observation observation() const { return observation_; }
  int obs_dim() const;
  int max_masters() const { return max_masters_; }  // the most masters of any scenario

 private:
  EnvOptions options_;
  bool dynamic_ = true;
  bool tubes_ = false;
  Observation observation_ = Observation::kLocal;
  int max_masters_ = 0;
  std::vector<PreparedScenario> scenarios_;
};

// Throws std::invalid_argument if an option value is out of range or not one of its choices.
void ValidateEnvOptions(const EnvOptions& options);

std::shared_ptr<const EnvScenarios> MakeEnvScenarios(std::vector<planner::Scenario> scenarios,
                                                     const EnvOptions& options);

}  // namespace wingman::worker
