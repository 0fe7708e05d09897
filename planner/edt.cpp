#include "planner/edt.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wingman::planner {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kDirectZ = 32;  // z lines up to this long: the direct minimum (see SquaredEdt3d)

// 1D squared distance transform of f (length n) into d: d[q] = min_p (q - p)^2 + f[p].
// v holds the envelope's parabola apexes, g their heights f[p] + p^2, z the boundaries; inv[k] is
// 1 / (2k) (a multiplication instead of a division: the boundaries only decide which parabola is
// lowest, and all values are integers, so the result stays exact).
inline void Dt1d(const float* f, float* d, int n, int* v, float* g, float* z, const float* inv) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const float fq = f[q];
    if (fq == kInf) continue;
    const float gq = fq + static_cast<float>(q * q);
    float s = -kInf;
    while (k >= 0) {
      s = (gq - g[k]) * inv[q - v[k]];
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    g[k] = gq;
    z[k] = k == 0 ? -kInf : s;
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  z[k + 1] = kInf;
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const float dq = static_cast<float>(q - v[j]);
    d[q] = dq * dq + (g[j] - static_cast<float>(v[j] * v[j]));
  }
}

}  // namespace

void SquaredEdt3d(const uint8_t* occ, int nx, int ny, int nz, std::vector<float>* out) {
  const int64_t n = static_cast<int64_t>(nx) * ny * nz;
  out->resize(static_cast<size_t>(n));
  float* g = out->data();
  // Pass 1 (x): 1D distance to the nearest obstacle along the row, by two sweeps.
  for (int64_t row = 0; row < static_cast<int64_t>(ny) * nz; ++row) {
    const uint8_t* o = occ + row * nx;
    float* d = g + row * nx;
    float last = kInf;
    for (int i = 0; i < nx; ++i) {
      if (o[i]) last = 0.0f;
      else if (last != kInf) last += 1.0f;
      d[i] = last;
    }
    last = kInf;
    for (int i = nx - 1; i >= 0; --i) {
      if (o[i]) last = 0.0f;
      else if (last != kInf) last += 1.0f;
      d[i] = std::min(d[i], last);
    }
    for (int i = 0; i < nx; ++i) d[i] = d[i] == kInf ? kInf : d[i] * d[i];
  }
  const int m = std::max({nx, ny, nz});
  std::vector<float> f(m), d(m), z(m + 1), gv(m), inv(m + 1, 0.0f);
  std::vector<int> v(m);
  for (int k = 1; k <= m; ++k) inv[k] = 0.5f / static_cast<float>(k);
  // Pass 2 (y) and pass 3 (z): lower envelopes of parabolas along the strided lines.
  for (int k = 0; k < nz; ++k) {
    for (int i = 0; i < nx; ++i) {
      float* base = g + static_cast<int64_t>(k) * nx * ny + i;
      for (int j = 0; j < ny; ++j) f[j] = base[static_cast<int64_t>(j) * nx];
      Dt1d(f.data(), d.data(), ny, v.data(), gv.data(), z.data(), inv.data());
      for (int j = 0; j < ny; ++j) base[static_cast<int64_t>(j) * nx] = d[j];
    }
  }
  const int64_t plane = static_cast<int64_t>(nx) * ny;
  if (nz <= kDirectZ) {
    // Short z lines (the thesis' city has 20 levels): the exact minimum over every level,
    // d_k = min_p f_p + (k - p)^2, a whole plane at a time. O(nz) per cell, but each step is one
    // vectorised min-add over contiguous memory, with no envelope bookkeeping and no strided
    // gathers: faster than the envelope below up to a few dozen levels.
    std::vector<float> in(g, g + n);
    for (int k = 0; k < nz; ++k) {
      float* out = g + k * plane;
      for (int p = 0; p < nz; ++p) {
        if (p == k) continue;  // out starts as in_k (the copy), the p = k term
        const float w = static_cast<float>((k - p) * (k - p));
        const float* src = in.data() + p * plane;
        for (int64_t c = 0; c < plane; ++c) out[c] = std::min(out[c], src[c] + w);
      }
    }
    return;
  }
  for (int64_t c = 0; c < plane; ++c) {
    float* base = g + c;
    for (int k = 0; k < nz; ++k) f[k] = base[k * plane];
    Dt1d(f.data(), d.data(), nz, v.data(), gv.data(), z.data(), inv.data());
    for (int k = 0; k < nz; ++k) base[k * plane] = d[k];
  }
}

ScalarField ClearanceEdt(const VoxelMap& map) {
  ScalarField field;
  field.nx = map.nx();
  field.ny = map.ny();
  field.nz = map.nz();
  SquaredEdt3d(map.occupancy().data(), map.nx(), map.ny(), map.nz(), &field.values);
  for (float& x : field.values) {
    const float r = std::sqrt(x);
    x = r > 1e30f ? kNoObstacleClearance : r;
  }
  return field;
}

ScalarField ClearanceBruteForce(const VoxelMap& map) {
  ScalarField field;
  field.nx = map.nx();
  field.ny = map.ny();
  field.nz = map.nz();
  std::vector<Eigen::Vector3i> obstacles;
  for (int k = 0; k < map.nz(); ++k)
    for (int j = 0; j < map.ny(); ++j)
      for (int i = 0; i < map.nx(); ++i)
        if (map.Occupied(i, j, k)) obstacles.emplace_back(i, j, k);
  field.values.assign(static_cast<size_t>(map.cells()), kNoObstacleClearance);
  for (int k = 0; k < map.nz(); ++k)
    for (int j = 0; j < map.ny(); ++j)
      for (int i = 0; i < map.nx(); ++i) {
        int64_t best = std::numeric_limits<int64_t>::max();
        for (const auto& o : obstacles) {
          const int64_t dx = o.x() - i, dy = o.y() - j, dz = o.z() - k;
          best = std::min(best, dx * dx + dy * dy + dz * dz);
        }
        if (!obstacles.empty()) field.values[map.Index(i, j, k)] = static_cast<float>(std::sqrt(static_cast<double>(best)));
      }
  return field;
}

}  // namespace wingman::planner
