#include "planner/edt.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace wingman::planner {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kDirectZ = 128;  // z lines up to this long: the direct minimum (DirectMin)
// y lines up to this long: the same (on the city, the direct minimum is about twice as fast on
// rows of 140 cells, the envelopes on rows of 280).
constexpr int kDirectY = 192;
constexpr int64_t kDirectTile = 512;  // DirectMin: columns per tile (nz * 2 KB, in L2 up to 128 levels)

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

// The strided lines first[c + q * stride] (q < n) of `columns` adjacent columns c, transformed
// in tiles of kTile columns: a tile is gathered into contiguous lines, transformed, and scattered
// back, so that every strided access reads or writes a whole cache line of adjacent columns
// instead of one float of it (the z lines of a 280x280x80 grid are a 306 KB plane apart).
constexpr int kTile = 16;

void TransformLines(float* first, int64_t columns, int64_t stride, int n, EdtWorkspace* w) {
  float* in = w->tile_in.data();
  float* out = w->tile_out.data();
  for (int64_t c0 = 0; c0 < columns; c0 += kTile) {
    const int width = static_cast<int>(std::min<int64_t>(kTile, columns - c0));
    float* base = first + c0;
    for (int q = 0; q < n; ++q) {
      const float* row = base + q * stride;
      for (int col = 0; col < width; ++col) in[col * n + q] = row[col];
    }
    for (int col = 0; col < width; ++col)
      Dt1d(in + col * n, out + col * n, n, w->v.data(), w->g.data(), w->z.data(), w->inv.data());
    for (int q = 0; q < n; ++q) {
      float* row = base + q * stride;
      for (int col = 0; col < width; ++col) row[col] = out[col * n + q];
    }
  }
}

// The largest of n values >= 0 (+inf included): non-negative floats order as their bit
// patterns, and an integer maximum vectorises where a float one (NaN semantics) does not.
float MaxOfNonNegative(const float* v, int n) {
  int32_t top = 0;
  for (int c = 0; c < n; ++c) {
    int32_t bits;
    std::memcpy(&bits, v + c, sizeof bits);
    top = std::max(top, bits);
  }
  float r;
  std::memcpy(&r, &top, sizeof r);
  return r;
}

float MinOfNonNegative(const float* v, int n) {
  int32_t low = std::numeric_limits<int32_t>::max();
  for (int c = 0; c < n; ++c) {
    int32_t bits;
    std::memcpy(&bits, v + c, sizeof bits);
    low = std::min(low, bits);
  }
  float r;
  std::memcpy(&r, &low, sizeof r);
  return r;
}

// A pass as the exact minimum over the levels, d_k = min_p f_p + (k - p)^2, where g holds nz
// levels of `plane` columns (the z pass: the grid's planes; the y pass: the rows of one plane),
// on tiles of kDirectTile adjacent columns: the tile's nz levels are copied into `buf` (in L2), and each
// output row is one vectorised min-add per level p over contiguous memory, with no envelope
// bookkeeping and no branches. O(nz) per cell, cheaper than the envelope's branchy O(1) up to
// about a hundred levels. Levels p with (k - p)^2 >= max_c d_k[c] (the minima so far, refreshed
// at r = |k - p| = 1, 2, 4, ...) are skipped: their candidates are at least that large, so the
// result is exact all the same; so are the levels of the tile that are +inf throughout (no
// obstacle in their plane, or row, of the y pass).
void DirectMin(float* g, int64_t plane, int nz, EdtWorkspace* w) {
  w->planes.resize(static_cast<size_t>(nz) * kDirectTile);
  float* const buf = w->planes.data();
  w->empty.resize(static_cast<size_t>(nz));
  uint8_t* const empty = w->empty.data();
  for (int64_t c0 = 0; c0 < plane; c0 += kDirectTile) {
    const int width = static_cast<int>(std::min<int64_t>(kDirectTile, plane - c0));
    for (int p = 0; p < nz; ++p) {
      float* const level = buf + p * kDirectTile;
      std::copy_n(g + p * plane + c0, width, level);
      empty[p] = MinOfNonNegative(level, width) == kInf;  // contributes nothing
    }
    for (int k = 0; k < nz; ++k) {
      float* const o = g + k * plane + c0;  // starts as f_k, the p = k term
      const float* const own = buf + k * kDirectTile;
      float top = MaxOfNonNegative(own, width);
      for (int r = 1; r < nz && static_cast<float>(r * r) < top; ++r) {
        const float w2 = static_cast<float>(r * r);
        if (k - r >= 0 && !empty[k - r]) {
          const float* src = buf + (k - r) * kDirectTile;
          for (int c = 0; c < width; ++c) o[c] = std::min(o[c], src[c] + w2);
        }
        if (k + r < nz && !empty[k + r]) {
          const float* src = buf + (k + r) * kDirectTile;
          for (int c = 0; c < width; ++c) o[c] = std::min(o[c], src[c] + w2);
        }
        if ((r & (r - 1)) == 0) {  // r a power of two: the bound from the minima so far
          top = MaxOfNonNegative(o, width);
        }
      }
    }
  }
}

}  // namespace

void SquaredEdt3d(const uint8_t* occ, int nx, int ny, int nz, std::vector<float>* out) {
  EdtWorkspace work;
  SquaredEdt3d(occ, nx, ny, nz, out, &work);
}

void SquaredEdt3d(const uint8_t* occ, int nx, int ny, int nz, std::vector<float>* out, EdtWorkspace* work) {
  const int64_t n = static_cast<int64_t>(nx) * ny * nz;
  out->resize(static_cast<size_t>(n));
  float* g = out->data();
  // Pass 1 (x): 1D distance to the nearest obstacle along the row, by two sweeps (branch-free:
  // inf + 1 = inf), squared on the way back (inf * inf = inf).
  for (int64_t row = 0; row < static_cast<int64_t>(ny) * nz; ++row) {
    const uint8_t* o = occ + row * nx;
    float* d = g + row * nx;
    float last = kInf;
    for (int i = 0; i < nx; ++i) {
      last = o[i] ? 0.0f : last + 1.0f;
      d[i] = last;
    }
    last = kInf;
    for (int i = nx - 1; i >= 0; --i) {
      last = o[i] ? 0.0f : last + 1.0f;
      const float m = std::min(d[i], last);
      d[i] = m * m;
    }
  }
  const int m = std::max({nx, ny, nz});
  work->tile_in.resize(static_cast<size_t>(kTile) * m);
  work->tile_out.resize(static_cast<size_t>(kTile) * m);
  work->z.resize(m + 1);
  work->g.resize(m);
  work->v.resize(m);
  if (work->inv.size() < static_cast<size_t>(m) + 1) {
    work->inv.assign(m + 1, 0.0f);
    for (int k = 1; k <= m; ++k) work->inv[k] = 0.5f / static_cast<float>(k);
  }
  // Pass 2 (y) and pass 3 (z): the direct minimum over the lines, or on lines longer than
  // kDirectY, kDirectZ the lower envelopes of parabolas along them.
  const int64_t plane = static_cast<int64_t>(nx) * ny;
  for (int k = 0; k < nz; ++k) {
    if (ny <= kDirectY) {
      DirectMin(g + k * plane, nx, ny, work);
    } else {
      TransformLines(g + k * plane, nx, nx, ny, work);
    }
  }
  if (nz <= kDirectZ) {
    DirectMin(g, plane, nz, work);
    return;
  }
  TransformLines(g, plane, plane, nz, work);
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
