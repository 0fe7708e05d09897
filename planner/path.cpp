#include "planner/path.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace wingman::planner {

std::vector<double> ArcLengths(const Path& path) {
  std::vector<double> s(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  return s;
}

double Length(const Path& path) {
  double l = 0;
  for (size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

Eigen::Vector3d PointAt(const Path& path, const std::vector<double>& s, double at) {
  if (path.empty()) return Eigen::Vector3d::Zero();
  if (at <= 0.0) return path.front();
  if (at >= s.back()) return path.back();
  const size_t i = static_cast<size_t>(std::upper_bound(s.begin(), s.end(), at) - s.begin());  // s[i-1] <= at < s[i]
  const double seg = s[i] - s[i - 1];
  const double t = seg > 0 ? (at - s[i - 1]) / seg : 0.0;
  return path[i - 1] + t * (path[i] - path[i - 1]);
}

Path Resample(const Path& path, double spacing) {
  if (path.size() < 2) return path;
  const auto s = ArcLengths(path);
  const double total = s.back();
  Path out;
  const int n = std::max(1, static_cast<int>(std::ceil(total / spacing - 1e-9)));
  // n segments of equal length total / n <= spacing.
  out.reserve(n + 1);
  for (int i = 0; i <= n; ++i) out.push_back(PointAt(path, s, total * i / n));
  out.front() = path.front();
  out.back() = path.back();
  return out;
}

double SummedSquaredCurvature(const Path& path) {
  double sum = 0.0;
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d a = path[i] - path[i - 1], b = path[i + 1] - path[i];
    const double la = a.norm(), lb = b.norm(), lc = (path[i + 1] - path[i - 1]).norm();
    if (la < 1e-12 || lb < 1e-12 || lc < 1e-12) continue;
    const double sin_theta = a.cross(b).norm() / (la * lb);
    const double kappa = 2.0 * sin_theta / lc;
    sum += kappa * kappa;
  }
  return sum;
}

double MinClearance(const ScalarField& clearance, const Path& path, double spacing) {
  if (path.empty()) return 0.0;
  double best = clearance.Interpolate(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / spacing)));
    for (int m = 1; m <= n; ++m) best = std::min(best, clearance.Interpolate(path[i - 1] + d * (double(m) / n)));
  }
  return best;
}

bool CollisionFree(const VoxelMap& map, const Path& path, double spacing) {
  if (path.empty()) return true;
  if (map.OccupiedAt(path.front())) return false;
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / spacing)));
    for (int m = 1; m <= n; ++m)
      if (map.OccupiedAt(path[i - 1] + d * (double(m) / n))) return false;
  }
  return true;
}

namespace {

// Closest points of segments p0-p1 and q0-q1: parameters s, t in [0, 1].
void SegmentSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                    const Eigen::Vector3d& q1, double* sp, double* tp) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-18 && e <= 1e-18) {
  } else if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *sp = s;
  *tp = t;
}

}  // namespace

Approach ClosestApproach(const Path& a, const Path& b) {
  Approach best;
  best.distance = std::numeric_limits<double>::infinity();
  if (a.empty() || b.empty()) return best;
  const auto sa = ArcLengths(a), sb = ArcLengths(b);
  auto consider = [&](size_t i, size_t j, double s, double t) {
    const Eigen::Vector3d pa = i + 1 < a.size() ? a[i] + s * (a[i + 1] - a[i]) : a[i];
    const Eigen::Vector3d pb = j + 1 < b.size() ? b[j] + t * (b[j + 1] - b[j]) : b[j];
    const double d = (pa - pb).norm();
    if (d < best.distance) {
      best.distance = d;
      best.point_a = pa;
      best.point_b = pb;
      best.arclength_a = sa[i] + (i + 1 < a.size() ? s * (sa[i + 1] - sa[i]) : 0.0);
      best.arclength_b = sb[j] + (j + 1 < b.size() ? t * (sb[j + 1] - sb[j]) : 0.0);
    }
  };
  const size_t na = std::max<size_t>(a.size() - 1, 1), nb = std::max<size_t>(b.size() - 1, 1);
  for (size_t i = 0; i < na; ++i) {
    const Eigen::Vector3d& p0 = a[i];
    const Eigen::Vector3d& p1 = a.size() > 1 ? a[i + 1] : a[i];
    for (size_t j = 0; j < nb; ++j) {
      const Eigen::Vector3d& q0 = b[j];
      const Eigen::Vector3d& q1 = b.size() > 1 ? b[j + 1] : b[j];
      // Cheap rejection: bounding spheres.
      const double ra = (p1 - p0).norm(), rb = (q1 - q0).norm();
      if ((p0 - q0).norm() - ra - rb > best.distance) continue;
      double s, t;
      SegmentSegment(p0, p1, q0, q1, &s, &t);
      consider(i, j, s, t);
    }
  }
  return best;
}

}  // namespace wingman::planner
