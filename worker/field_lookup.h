// Inlined look-ups for the environment's step loop: trilinear interpolation of a cell-centred
// float field and the cell containing a point. They compute exactly what
// planner::ScalarField::Interpolate computes (same clamping at the border), in float and without
// a call, because the step loop does one per step; tests/worker checks the two agree.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>

namespace wingman::worker {

// A non-owning view of a cell-centred float field, x fastest: index = i + nx * (j + ny * k).
struct FieldView {
  const float* values = nullptr;
  int nx = 0, ny = 0, nz = 0;

  int64_t Index(int i, int j, int k) const {
    return i + static_cast<int64_t>(nx) * (j + static_cast<int64_t>(ny) * k);
  }

  // Trilinear interpolation at a continuous point (cell (i, j, k) is centred at (i, j, k));
  // points outside are clamped to the border cells. Requires nx, ny, nz >= 1.
  float Interpolate(const Eigen::Vector3f& p) const {
    int i0, j0, k0, di, dj, dk;
    float tx, ty, tz;
    Axis(p.x(), nx, &i0, &di, &tx);
    Axis(p.y(), ny, &j0, &dj, &ty);
    Axis(p.z(), nz, &k0, &dk, &tz);
    const int64_t sy = static_cast<int64_t>(nx) * dj;
    const int64_t sz = static_cast<int64_t>(nx) * ny * dk;
    const float* c = values + Index(i0, j0, k0);
    const float c00 = c[0] + (c[di] - c[0]) * tx;
    const float c10 = c[sy] + (c[sy + di] - c[sy]) * tx;
    const float c01 = c[sz] + (c[sz + di] - c[sz]) * tx;
    const float c11 = c[sz + sy] + (c[sz + sy + di] - c[sz + sy]) * tx;
    const float c0 = c00 + (c10 - c00) * ty;
    const float c1 = c01 + (c11 - c01) * ty;
    return c0 + (c1 - c0) * tz;
  }

 private:
  // Lower cell index, step to the upper neighbour (0 on a one-cell axis) and the weight.
  static void Axis(float x, int n, int* i0, int* step, float* t) {
    x = std::clamp(x, 0.0f, static_cast<float>(n - 1));
    int i = static_cast<int>(x);  // x >= 0: truncation is floor
    if (i >= n - 1) i = std::max(n - 2, 0);
    *i0 = i;
    *step = n > 1 ? 1 : 0;
    *t = x - static_cast<float>(i);
  }
};

// The cell containing a point (nearest cell centre), clamped to the map.
inline Eigen::Vector3i CellOf(const Eigen::Vector3f& p, int nx, int ny, int nz) {
  auto axis = [](float x, int n) {
    const int i = static_cast<int>(x + 0.5f + 1.0f) - 1;  // floor(x + 0.5) for x >= -1.5
    return std::clamp(i, 0, n - 1);
  };
  return {axis(p.x(), nx), axis(p.y(), ny), axis(p.z(), nz)};
}

}  // namespace wingman::worker
