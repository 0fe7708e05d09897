// Hand-made scenarios for the environment's unit tests: a small map, a straight slave path along
// x and masters on straight paths, with the clearance computed by brute force, so that every
// expected value in the tests can be worked out by hand.
//
//   map 20 x 12 x 10 cells (diagonal sqrt(644) = 25.3772)
//   slave: (2, 6, 3) -> (17, 6, 3) along +x, points 1 cell apart, goal (17, 6, 3)
//   master (Crossing): along +y at x = 10, z = 3, from (10, 0, 3) to (10, 11, 3)
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "planner/scenario.h"
#include "planner/voxel_map.h"

namespace wingman::worker::testing {

inline planner::Path Line(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          double spacing = 1.0) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  planner::Path path;
  for (int i = 0; i <= n; ++i) path.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return path;
}

// Distance from every cell centre to the nearest occupied cell centre (0 inside), by brute force.
inline std::shared_ptr<const planner::ScalarField> BruteClearance(const planner::VoxelMap& map) {
  auto field = std::make_shared<planner::ScalarField>();
  field->nx = map.nx();
  field->ny = map.ny();
  field->nz = map.nz();
  field->values.assign(map.cells(), 1000.0f);
  for (int k = 0; k < map.nz(); ++k)
    for (int j = 0; j < map.ny(); ++j)
      for (int i = 0; i < map.nx(); ++i) {
        if (!map.Occupied(i, j, k)) continue;
        for (int c = 0; c < map.nz(); ++c)
          for (int b = 0; b < map.ny(); ++b)
            for (int a = 0; a < map.nx(); ++a) {
              const float d =
                  std::sqrt(float((a - i) * (a - i) + (b - j) * (b - j) + (c - k) * (c - k)));
              float& v = field->values[map.Index(a, b, c)];
              v = std::min(v, d);
            }
      }
  return field;
}

struct FixtureOptions {
  std::vector<Eigen::Vector3i> box_lo, box_hi;  // buildings
};

inline planner::Scenario BaseScenario(const FixtureOptions& f = {}) {
  auto map = std::make_shared<planner::VoxelMap>(20, 12, 10, 1.0);
  for (size_t b = 0; b < f.box_lo.size(); ++b) map->FillBox(f.box_lo[b], f.box_hi[b]);
  planner::Scenario s;
  s.clearance = BruteClearance(*map);
  s.map = map;
  s.map_id = "fixture";
  s.start = {2, 6, 3};
  s.goal = {17, 6, 3};
  s.slave_path = Line(s.start, s.goal);
  s.place = planner::ConflictPlace::kMiddle;
  s.conflict_point = {10, 6, 3};
  s.conflict_arclength = 8.0;
  return s;
}

// A master on a straight path; with start_offset chosen for master_timing = "scenario".
inline planner::MasterTrack Master(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double speed = 1.0, double start_offset = 0.0) {
  planner::MasterTrack m;
  m.path = Line(a, b);
  m.speed = speed;
  m.start_offset = start_offset;
  return m;
}

// The crossing master along +y at x = 10, z = 3: at slave step 8 the slave is at x = 10 (flown
// straight); with start_offset = -2 the master is at y = 6 at step 8 as well (0 + 8 - 2 = 6).
inline planner::MasterTrack Crossing() { return Master({10, 0, 3}, {10, 11, 3}, 1.0, -2.0); }

// A master far from the slave's path (top corner, never within 4 cells of it).
inline planner::MasterTrack FarAway() { return Master({0, 0, 9}, {0, 11, 9}, 1.0, 0.0); }

}  // namespace wingman::worker::testing
