// Path utilities: arc length, resampling, curvature, dense collision and clearance checks.
#pragma once

#include <vector>

#include "planner/scenario.h"
#include "planner/voxel_map.h"

namespace wingman::planner {

// Cumulative arc length at every point (front() = 0, back() = Length(path)).
std::vector<double> ArcLengths(const Path& path);
double Length(const Path& path);
// The point at arc length s (clamped to [0, Length]).
Eigen::Vector3d PointAt(const Path& path, const std::vector<double>& arclengths, double s);
// Points `spacing` apart along the path (the last spacing may be shorter; end points kept).
Path Resample(const Path& path, double spacing);
// Sum over interior points of the squared discrete (Menger) curvature
// kappa_i = 2 sin(theta_i) / |p_{i+1} - p_{i-1}|, theta_i the turning angle at p_i.
double SummedSquaredCurvature(const Path& path);
// The smallest interpolated clearance over samples at most `spacing` apart along the path.
double MinClearance(const ScalarField& clearance, const Path& path, double spacing = 0.1);
// True when no sample (at most `spacing` apart) lies in an occupied cell or outside the map.
bool CollisionFree(const VoxelMap& map, const Path& path, double spacing = 0.05);

struct Approach {
  double distance = 0.0;        // closest distance between the two paths
  double arclength_a = 0.0;     // where on path a (arc length)
  double arclength_b = 0.0;     // where on path b
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();
};
// The closest approach of two polylines (segment to segment, exact).
Approach ClosestApproach(const Path& a, const Path& b);

}  // namespace wingman::planner
