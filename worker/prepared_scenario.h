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

// The static master tube (path mode): the distance from a point to the nearest master path
// (polyline) and the nearest point on it, in O(1). Per master, each cell c stores either
//   - near the path (d(c) < exact_radius + sqrt(3)/2): every segment k with
//     d_k(c) <= d(c) + sqrt(3): a point p in the cell is within sqrt(3)/2 of c, so only those
//     can be nearest to p and the query is exact for every p with d(p) < exact_radius;
//   - farther: its nearest segment, and the query checks it and two neighbours each side
//     (an upper bound on d(p), at most sqrt(3) too far; far from the tube that only shifts the
//     observation a little, it never makes a collision).
class MasterPathField {
 public:
  MasterPathField(const std::vector<const planner::Path*>& paths, int nx, int ny, int nz,
                  float exact_radius);

  struct Nearest {
    float distance;
    Eigen::Vector3f point;
  };
  Nearest Query(const Eigen::Vector3f& p) const;
  // Exact (brute force over every segment), for tests.
  Nearest QueryExact(const Eigen::Vector3f& p) const;

 private:
  struct Segments {
    std::vector<float> ax, ay, az, dx, dy, dz, inv_len2;  // start point, direction, 1/|d|^2
    int size() const { return static_cast<int>(ax.size()); }
  };
  struct Cells {
    std::vector<int32_t> entry;       // [cell] >= 0: nearest segment; < 0: -(list + 1)
    std::vector<int32_t> list_begin;  // [lists + 1] CSR offsets into candidates
    std::vector<int32_t> candidates;  // segment indices
  };
  static void Closest(const Segments& s, int k, const Eigen::Vector3f& p, float* d2,
                      Eigen::Vector3f* q);
  int nx_, ny_, nz_;
  std::vector<Segments> masters_;
  std::vector<Cells> cells_;  // [master]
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

enum class Observation { kThesis, kSensing, kLocal };

struct PreparedScenario {
  std::shared_ptr<const planner::Scenario> source;
  std::string name;  // map id, conflict place and index in its set
  ArcTable slave;    // the slave's global path by horizontal arc length
  std::vector<PreparedMaster> masters;
  std::shared_ptr<const VerticalClearance> vertical;
  std::shared_ptr<const MasterPathField> tube;  // path mode only
  FieldView clearance;                          // distance to the nearest building, cells
  const uint8_t* occupancy = nullptr;           // the map's cells, x fastest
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
  bool dynamic() const { return dynamic_; }
  Observation observation() const { return observation_; }
  int obs_dim() const;
  int max_masters() const { return max_masters_; }  // the most masters of any scenario

 private:
  EnvOptions options_;
  bool dynamic_ = true;
  Observation observation_ = Observation::kLocal;
  int max_masters_ = 0;
  std::vector<PreparedScenario> scenarios_;
};

// Throws std::invalid_argument if an option value is out of range or not one of its choices.
void ValidateEnvOptions(const EnvOptions& options);

std::shared_ptr<const EnvScenarios> MakeEnvScenarios(std::vector<planner::Scenario> scenarios,
                                                     const EnvOptions& options);

}  // namespace wingman::worker
