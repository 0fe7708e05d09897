// FM² (thesis section 5.4; Garrido et al.): two Fast Marching waves.
//
//   1. First wave, from every obstacle: the clearance D (distance to the nearest obstacle). By
//      default it is computed exactly with the linear-time Euclidean distance transform (edt.h),
//      which is both exact and faster than a marching front; `first_wave: fmm` marches instead.
//   2. D normalised and saturated at `saturation` cells is the velocity map W = min(D, s) / s.
//   3. Second wave, from the goal over W: the arrival time T (the goal's "potential").
//   4. Gradient descent over the interpolated T from the start (eq. 5.10-5.11):
//        x_{k+1} = x_k - step * grad T(x_k) / |grad T(x_k)|
//      until the goal is within one step.
//
// Caching: W is computed once per map (SetMap), T once per goal (the last goal is kept), so many
// starts to one goal cost only the descent. Failures are statuses, not exceptions.
//
// Early stop (stop_at_start): the descent from a start only goes down T, so Plan pauses the
// second wave once the cells around the start are frozen (the cells of larger T are left: a third
// of two of the three benchmark cities, whose starts and goals are at opposite corners). Any read
// of T beyond what is frozen (the descent's, ArrivalAt, ExportArrival, a later start) first
// completes the wave, which then has the floats of an uninterrupted one: paths and arrival times
// are the same either way.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>

#include "planner/edt.h"
#include "planner/fast_marching.h"
#include "planner/scenario.h"
#include "planner/voxel_map.h"

namespace wingman::planner {

struct Fm2Options {
  double saturation = 4.0;       // clearance (cells) at which the velocity saturates to 1
  double min_velocity = 0.01;    // floor of W in free cells (keeps T finite next to obstacles)
  double step = 0.5;             // gradient-descent step, cells
  std::string first_wave = "edt";  // "edt" (exact, linear time) or "fmm" (marching front)
  FastMarchingOptions marching;  // order and deadline of the second wave (and of a marched first)
  bool stop_at_start = true;     // Plan: pause the second wave once the start's cells are frozen

  template <class V>
  void Visit(V& v) {
    v.Field("saturation", saturation, "clearance (cells) at which the FM² velocity saturates", 0.1, 1e4);
    v.Field("min_velocity", min_velocity, "floor of the velocity map in free cells", 1e-6, 1.0);
    v.Field("step", step, "gradient-descent step (cells)", 0.01, 10.0);
    v.Choice("first_wave", first_wave, "how the clearance is computed", {"edt", "fmm"});
    v.Field("stop_at_start", stop_at_start, "Plan pauses the second wave once the cells around the start are frozen (same path and times)");
    v.Section("marching", marching);
  }
  bool IsValid(std::string* why) const;
};

enum class PlanStatus {
  kSuccess,
  kInvalidOptions,
  kNoMap,
  kStartOutsideMap,
  kStartInObstacle,
  kGoalOutsideMap,
  kGoalInObstacle,
  kUnreachable,
  kDeadlineExceeded,
  kDescentFailed,
};
const char* ToString(PlanStatus status);  // "success", "start-in-obstacle", ...

struct PlanSummary {
  PlanStatus status = PlanStatus::kNoMap;
  std::string message;
  int64_t cells = 0;
  double velocity_ms = 0.0;  // first wave + W (0 when cached)
  double arrival_ms = 0.0;   // second wave (0 when cached)
  double path_ms = 0.0;      // gradient descent
  bool ok() const { return status == PlanStatus::kSuccess; }
};

struct PlanResult {
  PlanSummary summary;
  Path path;  // start ... goal, points `step` apart (the last segment may be shorter)
};

class Fm2Planner {
 public:
  explicit Fm2Planner(Fm2Options options = {});

  const Fm2Options& options() const { return options_; }
  // Computes the clearance and the velocity map W for `map` (the cached first wave).
  PlanSummary SetMap(std::shared_ptr<const VoxelMap> map);
  // Computes (or reuses) the arrival time T of the second wave from `goal`.
  PlanSummary SetGoal(const Eigen::Vector3d& goal);
  // Plans start -> goal: SetGoal(goal) (cached when unchanged), then the descent.
  PlanResult Plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal);
  // The descent from `start` to the current goal.
  PlanResult Descend(const Eigen::Vector3d& start);

  const std::shared_ptr<const VoxelMap>& map() const { return map_; }
  // Distance to the nearest obstacle, cells (the first wave).
  const std::shared_ptr<const ScalarField>& clearance() const { return clearance_; }
  const std::vector<float>& velocity() const { return velocity_; }  // W, x fastest
  bool has_goal() const { return has_goal_; }
  const Eigen::Vector3d& goal() const { return goal_; }
  // Arrival time of cell (i, j, k) from the current goal (kUnreached if not reached).
  float ArrivalAt(int i, int j, int k) const { return Arrival(i, j, k); }
  // Trilinearly interpolated arrival time over reached cells (kUnreached if none near).
  double ArrivalInterpolated(const Eigen::Vector3d& p) const;
  void ExportArrival(std::vector<float>* out) const {
    marcher_.Resume();
    marcher_.ExportTimes(out);
  }

 private:
  PlanStatus CheckPoint(const Eigen::Vector3d& p, bool is_start, std::string* message) const;
  // The second wave from `goal`; with `start`, paused once the cells around it are frozen.
  PlanSummary RunSecondWave(const Eigen::Vector3d& goal, const Eigen::Vector3d* start);
  // T of cell (i, j, k), completing a paused wave first where the cell is not frozen yet.
  float Arrival(int i, int j, int k) const {
    const float t = marcher_.Time(i, j, k);
    if (t != kUnreached || marcher_.complete() || marcher_.Settled(marcher_.PaddedIndex(i, j, k))) return t;
    marcher_.Resume();
    return marcher_.Time(i, j, k);
  }
  bool Direction(const Eigen::Vector3d& p, Eigen::Vector3d* dir) const;
  Eigen::Vector3d CellGradient(int i, int j, int k) const;

  Fm2Options options_;
  std::shared_ptr<const VoxelMap> map_;
  std::shared_ptr<const ScalarField> clearance_;
  // The same field, writable: SetMap refills it in place unless a caller still holds it.
  std::shared_ptr<ScalarField> clearance_store_;
  EdtWorkspace edt_work_;
  std::vector<float> velocity_;
  // Mutable: reading T of a paused wave completes it (the values are fixed either way), so the
  // const readers may advance it; a planner is used by one thread at a time.
  mutable FastMarcher marcher_;
  bool has_goal_ = false;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  PlanSummary goal_summary_;
};

}  // namespace wingman::planner
