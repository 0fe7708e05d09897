// Observations of the UAV avoidance environment. Two layouts, chosen by env.observation:
//
// `thesis` (eq. 6.1): the slave's position relative to its goal, 3 values.
//   index  value                                   normalisation           range
//   0..2   p - g  (x, y, z)                        / (nx, ny, nz)          [-1, 1]
//
// `sensing` (default), 14 values:
//   index  value                                   normalisation           range
//   0..2   p - g, slave relative to the goal       / (nx, ny, nz)          [-1, 1]
//   3..5   q - p, nearest master relative to the   / sensing_range, then   [-1, 1] (norm <= 1)
//          slave (dynamic: the master's position    scaled down to norm 1
//          at this step; path: the nearest point    if longer (keeps the
//          of the nearest master path)              direction)
//   6..8   v_m - v_s, that master's velocity       / (2 v), clipped        [-1, 1]
//          relative to the slave's (last step's
//          displacements; path mode: v_m = 0)
//   9      free height above p (to a building's    / nz                    [0, 1]
//          lower face or the map's top)
//   10     free height below p (to a roof or the   / nz                    [0, 1]
//          ground)
//   11     altitude z + 0.5 above the map's floor  / nz                    [0, 1]
//   12     progress s / L along the horizontal     -                       [0, 1]
//          projection of the global path
//   13     offset h above the global path's height / nz, clipped           [-1, 1]
//
// p: slave position, g: goal, nx, ny, nz: map size in cells, v: slave speed (cells per step).
// docs/environment.md has the same table with the reasons.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "worker/prepared_scenario.h"

namespace wingman::worker {

inline constexpr int kThesisObsDim = 3;
inline constexpr int kSensingObsDim = 14;

// What the sensing observation needs beyond the scenario's tables, for one step.
struct ObsInputs {
  Eigen::Vector3f pos;           // slave position
  Eigen::Vector3f vel;           // slave displacement over the last step
  Eigen::Vector3f master_point;  // nearest master (or nearest master-path point)
  Eigen::Vector3f master_vel;    // its displacement over the last step (0 in path mode)
  float s;                       // horizontal arc length flown along the global path
  float h;                       // offset above the global path's height
};

struct ObsScales {
  float inv_range;  // 1 / sensing_range
  float inv_2v;     // 1 / (2 v)
};

inline void WriteThesisObs(const PreparedScenario& sc, const Eigen::Vector3f& pos, float* out) {
  out[0] = (pos.x() - sc.goal.x()) / sc.extent.x();
  out[1] = (pos.y() - sc.goal.y()) / sc.extent.y();
  out[2] = (pos.z() - sc.goal.z()) / sc.extent.z();
}

inline void WriteSensingObs(const PreparedScenario& sc, const ObsScales& k, const ObsInputs& in,
                            float* out) {
  WriteThesisObs(sc, in.pos, out);
  Eigen::Vector3f rel = (in.master_point - in.pos) * k.inv_range;
  const float n2 = rel.squaredNorm();
  if (n2 > 1.0f) rel /= std::sqrt(n2);
  out[3] = rel.x();
  out[4] = rel.y();
  out[5] = rel.z();
  const Eigen::Vector3f dv = (in.master_vel - in.vel) * k.inv_2v;
  out[6] = std::clamp(dv.x(), -1.0f, 1.0f);
  out[7] = std::clamp(dv.y(), -1.0f, 1.0f);
  out[8] = std::clamp(dv.z(), -1.0f, 1.0f);
  const float inv_nz = 1.0f / sc.extent.z();
  out[9] = std::clamp(sc.vertical->Above(in.pos) * inv_nz, 0.0f, 1.0f);
  out[10] = std::clamp(sc.vertical->Below(in.pos) * inv_nz, 0.0f, 1.0f);
  out[11] = (in.pos.z() + 0.5f) * inv_nz;
  out[12] = in.s / sc.slave.length();
  out[13] = std::clamp(in.h * inv_nz, -1.0f, 1.0f);
}

}  // namespace wingman::worker
