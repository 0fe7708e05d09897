// Ceres cost functors of the path smoother (smoother.h). Each is templated on the scalar type T
// (double or ceres::Jet) so that Ceres differentiates it automatically; each is checked with
// ceres::GradientChecker in tests/planner/smoother_test.cpp.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "planner/scenario.h"

namespace wingman::planner {

inline double ScalarPart(double x) { return x; }
template <class S, int N>
double ScalarPart(const ceres::Jet<S, N>& x) { return x.a; }

// Trilinear interpolation of a ScalarField at a (possibly Jet) point, clamped to the border
// cells like ScalarField::Interpolate; differentiable inside each cell.
template <class T>
T InterpolateField(const ScalarField& f, const T* p) {
  int lo[3];
  T t[3];
  const int n[3] = {f.nx, f.ny, f.nz};
  for (int a = 0; a < 3; ++a) {
    const double x = ScalarPart(p[a]);
    if (x <= 0.0 || n[a] == 1) {
      lo[a] = 0;
      t[a] = T(0.0);
    } else if (x >= n[a] - 1) {
      lo[a] = std::max(n[a] - 2, 0);
      t[a] = T(1.0);
    } else {
      lo[a] = static_cast<int>(std::floor(x));
      t[a] = p[a] - T(static_cast<double>(lo[a]));
    }
  }
  auto at = [&](int di, int dj, int dk) {
    return T(static_cast<double>(f.At(std::min(lo[0] + di, f.nx - 1), std::min(lo[1] + dj, f.ny - 1),
                                      std::min(lo[2] + dk, f.nz - 1))));
  };
  const T c00 = at(0, 0, 0) + (at(1, 0, 0) - at(0, 0, 0)) * t[0];
  const T c10 = at(0, 1, 0) + (at(1, 1, 0) - at(0, 1, 0)) * t[0];
  const T c01 = at(0, 0, 1) + (at(1, 0, 1) - at(0, 0, 1)) * t[0];
  const T c11 = at(0, 1, 1) + (at(1, 1, 1) - at(0, 1, 1)) * t[0];
  const T c0 = c00 + (c10 - c00) * t[1];
  const T c1 = c01 + (c11 - c01) * t[1];
  return c0 + (c1 - c0) * t[2];
}

// Smoothness: r = w * (p_{i-1} - 2 p_i + p_{i+1})   (3 residuals; the second difference)
struct SmoothnessCost {
  explicit SmoothnessCost(double weight) : w(weight) {}
  template <class T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    for (int d = 0; d < 3; ++d) r[d] = T(w) * (a[d] - T(2.0) * b[d] + c[d]);
    return true;
  }
  double w;
};

// Fidelity to the FM² path: r = w * (p_i - q_i)   (3 residuals)
struct FidelityCost {
  FidelityCost(const Eigen::Vector3d& target, double weight) : q(target), w(weight) {}
  template <class T>
  bool operator()(const T* p, T* r) const {
    for (int d = 0; d < 3; ++d) r[d] = T(w) * (p[d] - T(q[d]));
    return true;
  }
  Eigen::Vector3d q;
  double w;
};

// Clearance: r = w * max(0, margin - D(p_i))   (1 residual; D the trilinear clearance, cells)
struct ClearanceCost {
  ClearanceCost(const ScalarField* field, double margin, double weight) : f(field), m(margin), w(weight) {}
  template <class T>
  bool operator()(const T* p, T* r) const {
    const T d = InterpolateField(*f, p);
    r[0] = ScalarPart(d) < m ? T(w) * (T(m) - d) : T(0.0);
    return true;
  }
  const ScalarField* f;
  double m;
  double w;
};

}  // namespace wingman::planner
