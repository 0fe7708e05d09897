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
// `local` (default), 55 values in fixed units: nothing depends on the map's size, so a policy
// carries over to maps of other sizes, and it sees three masters, when and how close each would
// pass, and the space ahead:
//   index  value                                   normalisation           range
//   0..2   g - p, goal relative to the slave       / 64, then scaled down  [-1, 1] (norm <= 1)
//                                                  to norm 1 if longer
//   3      g.z - p.z                               / 8, clipped            [-1, 1]
//   4..10  nearest observed master: q - p          / sensing_range, norm   [-1, 1]
//          (3), v_m - v_s (3), seen (1)             <= 1; / (2 v) clipped;
//                                                  seen = 0: all zeros
//   11..17 second-nearest observed master, alike
//   18, 19 free height above / below p             / 10, clipped           [0, 1]
//   20, 21 free height above / below the path       / 10, clipped           [0, 1]
//          point kAheadCells ahead (same offset h)
//   22     altitude z + 0.5                        / 40, clipped           [0, 1]
//   23     progress s / L                          -                       [0, 1]
//   24     horizontal path left, L - s             / 64, clipped           [0, 1]
//   25     offset h above the global path's height / 8, clipped            [-1, 1]
//   26     clearance at p (distance to the nearest / 5, clipped            [0, 1]
//          building, the collision field)
//   27..29 clearance at the point ahead (as 20),    / 5, clipped            [0, 1]
//          and 2 cells above and below it
//   30..36 third-nearest observed master, as 4..10
//   37..48 per master (nearest first, 4 values     seen = 0: 1, 1, 1, 0
//          each), from its observed r = q - p and   (far, late, wide miss)
//          w = v_m - v_s, both held constant:
//            distance |r|                          / 32, clipped           [0, 1]
//            time of closest approach              / 16, clipped           [0, 1]
//            t* = max(0, -r.w / |w|^2), steps
//            miss distance |r + w t*|              / sensing_range, clip   [0, 1]
//            its vertical part (r + w t*).z        / sensing_range, clip   [-1, 1]
//          The masters' positions beyond sensing_range keep only their direction in 4..10;
//          these values say how far they are and whether they would pass above or below.
//   49     the collision rule: 1 = the static tube  -                       {0, 1}
//          (env.collision = path: the masters' whole
//          paths are forbidden), 0 = moving masters.
//          Under the tube, 4..10 show the tube's point
//          nearest to p and 11..17 its point nearest
//          to the point ahead (as 20), both standing
//          still, so that a policy sees where the
//          tube lies across its way.
//   50..54 per action a (pitch -45, -25, 0, 25, 45   / kLookaheadSteps        [0, 1]
//          degrees): the steps the slave can hold
//          a before its first conflict, up to
//          kLookaheadSteps: leaving the map, a
//          building (as the endings), or a swept
//          separation under master_separation from
//          an observed master extrapolated at its
//          observed velocity (the static tube:
//          from the tube). 1: no conflict ahead.
// The masters are observed through env.sensing_noise / sensing_delay / sensing_miss; v_m is the
// difference of the last two observations (0 when the previous one was missed).
//
// p: slave position, g: goal, nx, ny, nz: map size in cells, v: slave speed (cells per step).
// docs/environment.md has the same tables with the reasons.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "worker/prepared_scenario.h"

namespace wingman::worker {

inline constexpr int kThesisObsDim = 3;
inline constexpr int kSensingObsDim = 14;
inline constexpr int kLocalObsDim = 55;
inline constexpr int kLocalMasters = 3;       // masters in the local observation
inline constexpr int kLocalThirdMaster = 30;  // first index of the third master
inline constexpr int kLocalEncounter = 37;    // first index of the per-master closest approach
inline constexpr int kLocalRule = 49;         // the collision rule (1: the static tube)
inline constexpr int kLocalLookahead = 50;    // first index of the per-action look-ahead
inline constexpr int kLookaheadSteps = 12;    // steps: horizon of the per-action look-ahead
inline constexpr float kDistanceScale = 32.0f;  // cells: distance to a master
inline constexpr float kEncounterSteps = 16.0f; // steps: time of closest approach
inline constexpr float kAheadCells = 4.0f;    // look-ahead of the clearance ahead, cells
inline constexpr float kGoalScale = 64.0f;    // cells
inline constexpr float kHeightScale = 8.0f;   // cells: goal height difference, offset h
inline constexpr float kFreeScale = 10.0f;    // cells: free height above and below
inline constexpr float kAltitudeScale = 40.0f;
inline constexpr float kClearanceScale = 5.0f;  // cells: clearance from buildings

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

// One observed master of the local observation (seen = false: nothing observed).
struct SeenMaster {
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  Eigen::Vector3f vel = Eigen::Vector3f::Zero();  // displacement over the last step
  bool seen = false;
};

// The local layout; `masters` are the observed masters, nearest first (at most kLocalMasters
// are written; missing ones are zeros, and their closest approach reads "far"); `static_tube`:
// the episode's collision rule is the static tube.
inline void WriteLocalObs(const PreparedScenario& sc, const ObsScales& k, const ObsInputs& in,
                          const SeenMaster* masters, int num_masters, bool static_tube,
                          float* out) {
  Eigen::Vector3f goal = (sc.goal - in.pos) * (1.0f / kGoalScale);
  const float g2 = goal.squaredNorm();
  if (g2 > 1.0f) goal /= std::sqrt(g2);
  out[0] = goal.x();
  out[1] = goal.y();
  out[2] = goal.z();
  out[3] = std::clamp((sc.goal.z() - in.pos.z()) * (1.0f / kHeightScale), -1.0f, 1.0f);
  for (int m = 0; m < kLocalMasters; ++m) {
    float* o = out + (m < 2 ? 4 + 7 * m : kLocalThirdMaster);
    float* e = out + kLocalEncounter + 4 * m;
    if (m >= num_masters || !masters[m].seen) {
      std::fill(o, o + 7, 0.0f);
      e[0] = e[1] = e[2] = 1.0f;
      e[3] = 0.0f;
      continue;
    }
    const Eigen::Vector3f r = masters[m].point - in.pos;
    const Eigen::Vector3f w = masters[m].vel - in.vel;
    const float w2 = w.squaredNorm();
    const float t_star = w2 > 1e-6f ? std::max(0.0f, -r.dot(w) / w2) : 0.0f;
    const Eigen::Vector3f miss = r + w * std::min(t_star, 1e4f);
    e[0] = std::min(r.norm() * (1.0f / kDistanceScale), 1.0f);
    e[1] = std::min(t_star * (1.0f / kEncounterSteps), 1.0f);
    e[2] = std::min(miss.norm() * k.inv_range, 1.0f);
    e[3] = std::clamp(miss.z() * k.inv_range, -1.0f, 1.0f);
    Eigen::Vector3f rel = (masters[m].point - in.pos) * k.inv_range;
    const float n2 = rel.squaredNorm();
    if (n2 > 1.0f) rel /= std::sqrt(n2);
    const Eigen::Vector3f dv = (masters[m].vel - in.vel) * k.inv_2v;
    o[0] = rel.x();
    o[1] = rel.y();
    o[2] = rel.z();
    o[3] = std::clamp(dv.x(), -1.0f, 1.0f);
    o[4] = std::clamp(dv.y(), -1.0f, 1.0f);
    o[5] = std::clamp(dv.z(), -1.0f, 1.0f);
    o[6] = 1.0f;
  }
  const float inv_free = 1.0f / kFreeScale;
  out[18] = std::clamp(sc.vertical->Above(in.pos) * inv_free, 0.0f, 1.0f);
  out[19] = std::clamp(sc.vertical->Below(in.pos) * inv_free, 0.0f, 1.0f);
  Eigen::Vector3f ahead = sc.slave.At(in.s + kAheadCells);
  ahead.z() += in.h;
  out[20] = std::clamp(sc.vertical->Above(ahead) * inv_free, 0.0f, 1.0f);
  out[21] = std::clamp(sc.vertical->Below(ahead) * inv_free, 0.0f, 1.0f);
  out[22] = std::clamp((in.pos.z() + 0.5f) * (1.0f / kAltitudeScale), 0.0f, 1.0f);
  const float length = sc.slave.length();
  out[23] = in.s / length;
  out[24] = std::clamp((length - in.s) * (1.0f / kGoalScale), 0.0f, 1.0f);
  out[25] = std::clamp(in.h * (1.0f / kHeightScale), -1.0f, 1.0f);
  const float inv_clear = 1.0f / kClearanceScale;
  const auto clear = [&](const Eigen::Vector3f& q) {
    return std::clamp(sc.clearance.Interpolate(q) * inv_clear, 0.0f, 1.0f);
  };
  out[26] = clear(in.pos);
  out[27] = clear(ahead);
  out[28] = clear(ahead + Eigen::Vector3f(0.0f, 0.0f, 2.0f));
  out[29] = clear(ahead - Eigen::Vector3f(0.0f, 0.0f, 2.0f));
  out[kLocalRule] = static_tube ? 1.0f : 0.0f;
}

}  // namespace wingman::worker
