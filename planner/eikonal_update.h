// The upwind finite-difference update of one cell of the Eikonal equation |grad T| F = 1 (thesis
// eq. 5.6-5.9; Sethian 1996), shared by the two narrow-band queues of FastMarcher (the heap in
// fast_marching.cpp, the untidy buckets in untidy_marching.cpp). Grid spacing h = 1; f = 1 / F.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "planner/fast_marching.h"

namespace wingman::planner::eikonal {

// First order: T solves sum over axes of max(T - T_axis, 0)^2 = f^2, where T_axis = x, y, z is
// the smaller frozen neighbour time on that axis (kUnreached where neither is frozen). With the
// minima sorted a <= b <= d: one dimension T = a + f while f <= b - a; two, r = T - a solves
// r^2 + (r - bb)^2 = f^2 while r <= d - a; else three. (The vectorised copy of these formulas in
// untidy_marching.cpp gives the same floats: keep the two in step.)
inline float Update1(float x, float y, float z, float f) {
  const float lo = std::min(x, y), hi = std::max(x, y);
  const float a = std::min(lo, z);
  const float mid = std::max(lo, z);
  const float b = std::min(mid, hi), d = std::max(mid, hi);
  const float bb = b - a;
  if (f <= bb) return a + f;  // one dimension
  float r = 0.5f * (bb + std::sqrt(2.0f * f * f - bb * bb));
  const float dd = d - a;
  if (r <= dd) return a + r;  // two
  const float sum = bb + dd;  // three
  const float q = sum * sum - 3.0f * (bb * bb + dd * dd - f * f);
  r = (sum + std::sqrt(std::max(q, 0.0f))) * (1.0f / 3.0f);
  return a + r;
}

// The neighbour offsets of cell c: `table` holds, per position c & 63 in a 4x4x4 brick, the
// offsets of the six neighbours -x, +x, -y, +y, -z, +z (rows of 8; FastMarcher::Offsets).
inline const int32_t* Offsets(const int32_t* table, int32_t c) { return table + static_cast<size_t>(c & 63) * 8; }

// The same from the frozen times t around cell c.
inline float Update1(const float* t, int32_t c, const int32_t* table, float f) {
  const int32_t* o = Offsets(table, c);
  return Update1(std::min(t[c + o[0]], t[c + o[1]]), std::min(t[c + o[2]], t[c + o[3]]),
                 std::min(t[c + o[4]], t[c + o[5]]), f);
}

// Second order: where both upwind neighbours on an axis are frozen and T2 <= T1, that axis
// contributes (9/4) (T - (4 T1 - T2) / 3)^2, else (T - T1)^2; solved in double.
inline float Update2(const float* t, int32_t c, const int32_t* table, float inv_speed) {
  const int32_t* o = Offsets(table, c);
  double wa[3], wb[3];
  int n = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int32_t lo_cell = c + o[2 * axis], hi_cell = c + o[2 * axis + 1];
    const float lo = t[lo_cell], hi = t[hi_cell];
    int m;
    int32_t n1;
    float t1;
    if (lo <= hi) {
      m = 2 * axis;
      n1 = lo_cell;
      t1 = lo;
    } else {
      m = 2 * axis + 1;
      n1 = hi_cell;
      t1 = hi;
    }
    if (t1 == kUnreached) continue;
    const float t2 = t[n1 + Offsets(table, n1)[m]];
    if (t2 <= t1) {
      wa[n] = 2.25;
      wb[n] = (4.0 * t1 - t2) / 3.0;
    } else {
      wa[n] = 1.0;
      wb[n] = t1;
    }
    ++n;
  }
  // Axes in increasing wb; the quadratic grows one axis at a time while its root exceeds the next.
  for (int x = 1; x < n; ++x)
    for (int y = x; y > 0 && wb[y] < wb[y - 1]; --y) {
      std::swap(wb[y], wb[y - 1]);
      std::swap(wa[y], wa[y - 1]);
    }
  const double f = inv_speed;
  const double base = wb[0];
  double A = 0, B = 0, C = -f * f, sol = base + f / std::sqrt(wa[0]);
  for (int m = 0; m < n; ++m) {
    const double b = wb[m] - base;
    A += wa[m];
    B += -2.0 * wa[m] * b;
    C += wa[m] * b * b;
    const double disc = B * B - 4.0 * A * C;
    if (disc < 0) break;
    const double r = (-B + std::sqrt(disc)) / (2.0 * A);
    sol = base + r;
    if (m + 1 < n && sol <= wb[m + 1]) break;
  }
  return static_cast<float>(sol);
}

}  // namespace wingman::planner::eikonal
