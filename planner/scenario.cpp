#include "planner/scenario.h"

#include <algorithm>
#include <cmath>

namespace wingman::planner {

const char* ToString(ConflictPlace place) {
  switch (place) {
    case ConflictPlace::kNearStart: return "near-start";
    case ConflictPlace::kMiddle: return "middle";
    case ConflictPlace::kNearGoal: return "near-goal";
  }
  return "unknown";
}

bool ParseConflictPlace(const std::string& text, ConflictPlace* place) {
  ConflictPlace p;
  if (text == "near-start") p = ConflictPlace::kNearStart;
  else if (text == "middle") p = ConflictPlace::kMiddle;
  else if (text == "near-goal") p = ConflictPlace::kNearGoal;
  else return false;
  if (place) *place = p;
  return true;
}

std::vector<Scenario> EvenlySpread(const std::vector<Scenario>& scenarios, int64_t count) {
  const int64_t n = static_cast<int64_t>(scenarios.size());
  if (count >= n) return scenarios;
  std::vector<Scenario> out;
  out.reserve(static_cast<size_t>(std::max<int64_t>(count, 0)));
  for (int64_t i = 0; i < count; ++i) out.push_back(scenarios[static_cast<size_t>(i * n / count)]);
  return out;
}

double ScalarField::Interpolate(const Eigen::Vector3d& p) const {
  if (nx <= 0 || ny <= 0 || nz <= 0) return 0.0;
  auto axis = [](double x, int n, int* i0, int* i1, double* t) {
    x = std::clamp(x, 0.0, static_cast<double>(n - 1));
    int i = static_cast<int>(std::floor(x));
    if (i >= n - 1) i = std::max(n - 2, 0);
    *i0 = i;
    *i1 = std::min(i + 1, n - 1);
    *t = x - i;
  };
  int i0, i1, j0, j1, k0, k1;
  double tx, ty, tz;
  axis(p.x(), nx, &i0, &i1, &tx);
  axis(p.y(), ny, &j0, &j1, &ty);
  axis(p.z(), nz, &k0, &k1, &tz);
  const double c000 = At(i0, j0, k0), c100 = At(i1, j0, k0), c010 = At(i0, j1, k0), c110 = At(i1, j1, k0);
  const double c001 = At(i0, j0, k1), c101 = At(i1, j0, k1), c011 = At(i0, j1, k1), c111 = At(i1, j1, k1);
  const double c00 = c000 + (c100 - c000) * tx, c10 = c010 + (c110 - c010) * tx;
  const double c01 = c001 + (c101 - c001) * tx, c11 = c011 + (c111 - c011) * tx;
  const double c0 = c00 + (c10 - c00) * ty, c1 = c01 + (c11 - c01) * ty;
  return c0 + (c1 - c0) * tz;
}

}  // namespace wingman::planner
