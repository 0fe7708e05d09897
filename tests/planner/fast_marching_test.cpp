// Fast Marching against exact solutions: a point source in free space (error bounds below), a
// plane source (exact), a geodesic around a wall, symmetry, several sources, obstacles, the
// untidy queue against the exact heap order, statuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "planner/edt.h"
#include "planner/fast_marching.h"
#include "planner/maps.h"

namespace wingman::planner {
namespace {

constexpr int kN = 41, kC = 20;

std::vector<float> Uniform(int nx, int ny, int nz, float v = 1.0f) {
  return std::vector<float>(static_cast<size_t>(nx) * ny * nz, v);
}

struct Errors {
  double max_abs = 0, max_rel_far = 0;  // relative error over cells at distance >= 10
  double min_signed = 1e9;
};

Errors PointSourceErrors(const FastMarchingOptions& o, const std::vector<FmSource>& src) {
  std::vector<float> t;
  const FmSummary s = FastMarch(kN, kN, kN, Uniform(kN, kN, kN), src, o, &t);
  EXPECT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(s.frozen, kN * kN * kN);
  Errors e;
  for (int k = 0; k < kN; ++k)
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        const double d = std::sqrt(double((i - kC) * (i - kC) + (j - kC) * (j - kC) + (k - kC) * (k - kC)));
        const double err = t[i + kN * (j + kN * k)] - d;
        e.max_abs = std::max(e.max_abs, std::fabs(err));
        e.min_signed = std::min(e.min_signed, err);
        if (d >= 10) e.max_rel_far = std::max(e.max_rel_far, std::fabs(err) / d);
      }
  return e;
}

std::vector<FmSource> Ball(int radius) {
  std::vector<FmSource> src;
  for (int k = -radius; k <= radius; ++k)
    for (int j = -radius; j <= radius; ++j)
      for (int i = -radius; i <= radius; ++i) {
        const double d = std::sqrt(double(i * i + j * j + k * k));
        if (d <= radius) src.push_back({kC + i, kC + j, kC + k, static_cast<float>(d)});
      }
  return src;
}

// Stated bounds on a 41^3 grid, distances up to 34.6 cells:
//   single-cell source, order 1: |T - d| <= 1.8 cells, relative <= 12% at d >= 10, T >= d
//   single-cell source, order 2: |T - d| <= 0.65 cells, relative <= 6% at d >= 10
//   exact ball of radius 3, order 1: relative <= 7.5% at d >= 10; order 2: |T - d| <= 0.3, relative <= 2.5%
TEST(FastMarching, PointSourceFirstOrder) {
  for (const char* q : {"heap", "untidy"}) {
    FastMarchingOptions o;
    o.queue = q;
    const Errors e = PointSourceErrors(o, {{kC, kC, kC, 0.0f}});
    EXPECT_LE(e.max_abs, 1.8) << q;
    EXPECT_LE(e.max_rel_far, 0.12) << q;
    EXPECT_GE(e.min_signed, -1e-4) << q << ": first-order FMM never underestimates the distance";
    const Errors b = PointSourceErrors(o, Ball(3));
    EXPECT_LE(b.max_rel_far, 0.075) << q;
  }
}

TEST(FastMarching, PointSourceSecondOrder) {
  for (const char* q : {"heap", "untidy"}) {
    FastMarchingOptions o1, o2;
    o1.queue = o2.queue = q;
    o2.order = 2;
    const Errors e1 = PointSourceErrors(o1, {{kC, kC, kC, 0.0f}});
    const Errors e2 = PointSourceErrors(o2, {{kC, kC, kC, 0.0f}});
    EXPECT_LE(e2.max_abs, 0.65) << q;
    EXPECT_LE(e2.max_rel_far, 0.06) << q;
    EXPECT_LT(e2.max_abs, 0.5 * e1.max_abs) << q << ": second order is more accurate";
    const Errors b = PointSourceErrors(o2, Ball(3));
    EXPECT_LE(b.max_abs, 0.3) << q;
    EXPECT_LE(b.max_rel_far, 0.025) << q;
  }
}

TEST(FastMarching, PlaneSourceIsExact) {
  const int nx = 30, ny = 12, nz = 9;
  for (int order : {1, 2}) {
    for (const char* q : {"heap", "untidy"}) {
      FastMarchingOptions o;
      o.order = order;
      o.queue = q;
      std::vector<FmSource> src;
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j) src.push_back({0, j, k, 0.0f});
      std::vector<float> t;
      // Speed 2: T = x / 2 exactly.
      ASSERT_TRUE(FastMarch(nx, ny, nz, Uniform(nx, ny, nz, 2.0f), src, o, &t).ok());
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) EXPECT_NEAR(t[i + nx * (j + ny * k)], i / 2.0, 1e-5) << order << q;
    }
  }
}

TEST(FastMarching, GeodesicAroundAWall) {
  // A wall x = 30, y in [0, 29], all heights; the source (10, 20) and the target (50, 20) see each
  // other only around the wall's end: the geodesic passes the corners (29.5, 29.5) and (30.5, 29.5).
  const int nx = 61, ny = 41, nz = 3;
  auto speed = Uniform(nx, ny, nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j <= 29; ++j) speed[30 + nx * (j + ny * k)] = 0.0f;
  const double geodesic = 2.0 * std::hypot(19.5, 9.5) + 1.0;
  for (int order : {1, 2}) {
    FastMarchingOptions o;
    o.order = order;
    std::vector<float> t;
    ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{10, 20, 1, 0.0f}}, o, &t).ok());
    const double at = t[50 + nx * (20 + ny * 1)];
    EXPECT_GT(at, 40.0 + 3.0) << "the wave went around the wall, not through it";
    // Stated: within 6% (order 1: 46.47 measured) and 3% (order 2: 45.36) of the 44.38 geodesic.
    EXPECT_NEAR(at, geodesic, (order == 1 ? 0.06 : 0.03) * geodesic) << "order " << order;
    EXPECT_GT(at, geodesic - 1e-3) << "the grid cannot beat the continuous geodesic";
    EXPECT_EQ(t[30 + nx * (10 + ny * 1)], kUnreached) << "obstacle cells are never reached";
  }
}

TEST(FastMarching, Symmetry) {
  // A map symmetric under x -> nx-1-x and y -> ny-1-y with the source at the centre.
  const int nx = 31, ny = 25, nz = 7;
  auto speed = Uniform(nx, ny, nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const float v = 0.3f + 0.7f * static_cast<float>(((std::abs(i - 15) * 7 + std::abs(j - 12) * 13 + k * 5) % 10)) / 10.0f;
        speed[i + nx * (j + ny * k)] = (std::abs(i - 15) == 6 && std::abs(j - 12) < 8) ? 0.0f : v;
      }
  for (int order : {1, 2}) {
    for (const char* q : {"heap", "untidy"}) {
      FastMarchingOptions o;
      o.order = order;
      o.queue = q;
      std::vector<float> t;
      ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{15, 12, 3, 0.0f}}, o, &t).ok());
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const float a = t[i + nx * (j + ny * k)];
            const float bx = t[(nx - 1 - i) + nx * (j + ny * k)];
            const float by = t[i + nx * ((ny - 1 - j) + ny * k)];
            if (a == kUnreached) {
              EXPECT_EQ(bx, kUnreached);
              continue;
            }
            EXPECT_NEAR(a, bx, 1e-4f * (1 + a)) << order << q;
            EXPECT_NEAR(a, by, 1e-4f * (1 + a)) << order << q;
          }
    }
  }
}

TEST(FastMarching, SeveralSourcesGiveTheNearest) {
  const int nx = 40, ny = 20, nz = 10;
  const auto speed = Uniform(nx, ny, nz);
  std::vector<float> a, b, both;
  ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{5, 10, 5, 0.0f}}, {}, &a).ok());
  ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{34, 10, 5, 1.5f}}, {}, &b).ok());
  ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{5, 10, 5, 0.0f}, {34, 10, 5, 1.5f}}, {}, &both).ok());
  for (size_t c = 0; c < both.size(); ++c) {
    EXPECT_LE(both[c], std::min(a[c], b[c]) + 1e-4f);
    EXPECT_GE(both[c], std::min(a[c], b[c]) - 0.3f);  // only near the meeting surface
  }
  EXPECT_FLOAT_EQ(both[34 + nx * (10 + ny * 5)], 1.5f);
}

TEST(FastMarching, EnclosedRegionIsUnreached) {
  const int n = 12;
  auto speed = Uniform(n, n, n);
  for (int k = 2; k <= 8; ++k)
    for (int j = 2; j <= 8; ++j)
      for (int i = 2; i <= 8; ++i)
        if (i == 2 || i == 8 || j == 2 || j == 8 || k == 2 || k == 8) speed[i + n * (j + n * k)] = 0.0f;
  std::vector<float> t;
  const FmSummary s = FastMarch(n, n, n, speed, {{0, 0, 0, 0.0f}}, {}, &t);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(t[5 + n * (5 + n * 5)], kUnreached);
  EXPECT_LT(s.frozen, n * n * n - 7 * 7 * 7 + 1);
}

TEST(FastMarching, UntidyQueueMatchesTheHeapWithinABucket) {
  // Uneven speeds (0.25 .. 1), so that the order inside a bucket matters.
  const int nx = 50, ny = 40, nz = 20;
  std::vector<float> speed(static_cast<size_t>(nx) * ny * nz);
  uint32_t h = 12345;
  for (auto& v : speed) {
    h = h * 1664525u + 1013904223u;
    v = 0.25f + 0.75f * static_cast<float>(h >> 8) / 16777216.0f;
  }
  for (int order : {1, 2}) {
    FastMarchingOptions heap;
    heap.queue = "heap";
    heap.order = order;
    std::vector<float> exact, t;
    ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{25, 20, 10, 0.0f}}, heap, &exact).ok());
    for (double bw : {0.5, 0.2, 0.05, 0.01}) {
      FastMarchingOptions o;
      o.order = order;
      o.bucket_width = bw;
      ASSERT_TRUE(FastMarch(nx, ny, nz, speed, {{25, 20, 10, 0.0f}}, o, &t).ok());
      double max_diff = 0;
      for (size_t c = 0; c < t.size(); ++c) max_diff = std::max(max_diff, double(std::fabs(t[c] - exact[c])));
      if (order == 1) {
        // The bound: one bucket width in time units (bucket_width * h / F_max, F_max ~ 1 here);
        // measured 0.077, 0.022, 0.0008, 0.0000 for the four widths.
        EXPECT_LE(max_diff, 0.5 * bw) << "bucket width " << bw;
      } else {
        // Second order: which stencil a cell uses depends on which neighbours are frozen when it
        // is updated, so the two queues give two (equally accurate, see PointSourceSecondOrder)
        // second-order solutions that differ by up to ~0.7 cells here.
        EXPECT_LE(max_diff, 1.0) << "bucket width " << bw;
      }
    }
  }
}

TEST(FastMarching, Statuses) {
  const int n = 10;
  auto speed = Uniform(n, n, n);
  speed[3 + n * (3 + n * 3)] = 0.0f;
  std::vector<float> t;
  EXPECT_EQ(FastMarch(n, n, n, speed, {}, {}, &t).status, FmStatus::kNoSource);
  EXPECT_EQ(FastMarch(n, n, n, speed, {{3, 3, 3, 0.0f}}, {}, &t).status, FmStatus::kInvalidInput);
  EXPECT_EQ(FastMarch(n, n, n, speed, {{10, 0, 0, 0.0f}}, {}, &t).status, FmStatus::kInvalidInput);
  // Source times: finite and >= 0 (-0 is +0), in both queues.
  for (const char* q : {"heap", "untidy"}) {
    FastMarchingOptions o;
    o.queue = q;
    for (const float bad_time : {-0.5f, std::numeric_limits<float>::quiet_NaN(),
                                 std::numeric_limits<float>::infinity()}) {
      const FmSummary s = FastMarch(n, n, n, speed, {{1, 2, 3, bad_time}}, o, &t);
      EXPECT_EQ(s.status, FmStatus::kInvalidInput) << q << " " << bad_time;
      EXPECT_NE(s.message.find("source cell (1, 2, 3) has time"), std::string::npos) << s.message;
      EXPECT_EQ(std::count(t.begin(), t.end(), kUnreached), static_cast<long>(t.size()));
    }
    ASSERT_TRUE(FastMarch(n, n, n, speed, {{1, 2, 3, -0.0f}}, o, &t).ok()) << q;
    EXPECT_FALSE(std::signbit(t[1 + n * (2 + n * 3)])) << q;
    EXPECT_EQ(t[1 + n * (2 + n * 3)], 0.0f);
  }
  FastMarchingOptions bad;
  bad.order = 3;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("order"), std::string::npos);
  EXPECT_EQ(FastMarch(n, n, n, speed, {{0, 0, 0, 0.0f}}, bad, &t).status, FmStatus::kInvalidInput);
  // A deadline far below what the wave needs.
  const int m = 120;
  for (const char* q : {"heap", "untidy"}) {
    FastMarchingOptions o;
    o.queue = q;
    o.deadline_ms = 1e-6;
    const FmSummary s = FastMarch(m, m, m, Uniform(m, m, m), {{0, 0, 0, 0.0f}}, o, &t);
    EXPECT_EQ(s.status, FmStatus::kDeadlineExceeded) << q;
    EXPECT_NE(s.message.find("deadline"), std::string::npos);
  }
}

}  // namespace
}  // namespace wingman::planner

namespace wingman::planner {
namespace {

// The vectorised untidy update (AVX2 + FMA, where the CPU has them) gives the scalar update's
// floats bit for bit, on the FM² velocity map of the default city: the planned paths, and so the
// scenario library and every learning figure measured on it, do not depend on the CPU.
TEST(FastMarching, VectorisedUpdateEqualsTheScalarOneBitForBit) {
  const VoxelMap map = GenerateCity(CityOptions{}, 1);
  const ScalarField clearance = ClearanceEdt(map);
  std::vector<float> speed(clearance.values.size());
  for (size_t c = 0; c < speed.size(); ++c) {
    speed[c] = map.occupancy()[c] ? 0.0f : std::max(std::min(clearance.values[c], 4.0f) / 4.0f, 0.01f);
  }
  FastMarchingOptions scalar, vector;
  scalar.vectorize = false;
  std::vector<float> ts, tv;
  FmSource goal{60, 60, 6, 0.0f};
  while (map.Occupied(goal.i, goal.j, goal.k)) --goal.i;  // the first free cell along x
  ASSERT_TRUE(FastMarch(map.nx(), map.ny(), map.nz(), speed, {goal}, scalar, &ts).ok());
  ASSERT_TRUE(FastMarch(map.nx(), map.ny(), map.nz(), speed, {goal}, vector, &tv).ok());
  ASSERT_EQ(ts.size(), tv.size());
  size_t differ = 0, reached = 0;
  for (size_t c = 0; c < ts.size(); ++c) {
    differ += std::memcmp(&ts[c], &tv[c], sizeof(float)) != 0;
    reached += ts[c] != kUnreached;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(reached, ts.size() / 2);
}

}  // namespace
}  // namespace wingman::planner

namespace wingman::planner {
namespace {

// One marcher reused across queues and speed maps (the untidy queue's per-cell records and the
// heap's lazily allocated index) gives the floats of a fresh one, bit for bit.
TEST(FastMarching, AReusedMarcherGivesTheFloatsOfAFreshOne) {
  const VoxelMap map = GenerateCity(CityOptions{}, 3);
  const ScalarField clearance = ClearanceEdt(map);
  std::vector<float> speed(clearance.values.size()), uniform(clearance.values.size(), 1.0f);
  for (size_t c = 0; c < speed.size(); ++c)
    speed[c] = map.occupancy()[c] ? 0.0f : std::max(std::min(clearance.values[c], 4.0f) / 4.0f, 0.01f);
  FmSource goal{50, 40, 5, 0.25f};
  while (map.Occupied(goal.i, goal.j, goal.k)) --goal.i;
  FastMarcher reused;
  reused.Resize(map.nx(), map.ny(), map.nz());
  // (The first-order untidy wave keeps T in its tentative array, the others in their own: the
  // order alternates too, so that neither reads what the other left.)
  int run = 0;
  for (const char* q : {"untidy", "heap", "untidy", "heap", "untidy", "untidy"}) {
    for (const std::vector<float>* s : {&uniform, &speed}) {
      FastMarchingOptions o;
      o.queue = q;
      o.order = 1 + (run++ / 3) % 2;
      std::vector<float> fresh, again;
      ASSERT_TRUE(FastMarch(map.nx(), map.ny(), map.nz(), *s, {goal}, o, &fresh).ok());
      reused.SetSpeed(s->data());
      ASSERT_TRUE(reused.Run({goal}, o).ok()) << q;
      reused.ExportTimes(&again);
      ASSERT_EQ(fresh.size(), again.size());
      EXPECT_EQ(std::memcmp(fresh.data(), again.data(), fresh.size() * sizeof(float)), 0)
          << q << " order " << o.order;
    }
  }
}

}  // namespace
}  // namespace wingman::planner

namespace wingman::planner {
namespace {

// A wave paused once some cells are frozen holds final times for the frozen cells, kUnreached for
// the others, and after Resume() the floats of an uninterrupted wave, bit for bit; the next wave
// on the same speed map (no SetSpeed between) starts clean.
TEST(FastMarching, APausedWaveResumesToTheFloatsOfAnUninterruptedOne) {
  const VoxelMap map = GenerateCity(CityOptions{}, 2);
  const ScalarField clearance = ClearanceEdt(map);
  std::vector<float> speed(clearance.values.size());
  for (size_t c = 0; c < speed.size(); ++c)
    speed[c] = map.occupancy()[c] ? 0.0f : std::max(std::min(clearance.values[c], 4.0f) / 4.0f, 0.01f);
  FmSource goal{55, 50, 6, 0.0f};
  while (map.Occupied(goal.i, goal.j, goal.k)) --goal.i;
  FmSource near{10, 12, 5, 0.0f};
  while (map.Occupied(near.i, near.j, near.k)) ++near.i;
  for (const char* q : {"untidy", "heap"}) {
    for (int order : {1, 2}) {
      FastMarchingOptions o;
      o.queue = q;
      o.order = order;
      std::vector<float> whole, resumed;
      ASSERT_TRUE(FastMarch(map.nx(), map.ny(), map.nz(), speed, {goal}, o, &whole).ok());
      FastMarcher m;
      m.Resize(map.nx(), map.ny(), map.nz());
      m.SetSpeed(speed.data());
      for (int pass = 0; pass < 2; ++pass) {  // the second pass reuses the marcher as it is
        const int32_t stop = m.PaddedIndex(near.i, near.j, near.k);
        const FmSummary s = m.Run({goal}, o, {stop});
        ASSERT_TRUE(s.ok()) << s.message;
        EXPECT_FALSE(m.complete()) << q << " order " << order;
        EXPECT_TRUE(m.Settled(stop));
        size_t frozen = 0, unreached = 0;
        for (int k = 0; k < map.nz(); ++k)
          for (int j = 0; j < map.ny(); ++j)
            for (int i = 0; i < map.nx(); ++i) {
              const float t = m.Time(i, j, k), want = whole[map.Index(i, j, k)];
              if (t == kUnreached) {
                ++unreached;
              } else {
                ++frozen;
                ASSERT_EQ(std::memcmp(&t, &want, sizeof t), 0) << q << " order " << order;
              }
            }
        EXPECT_GT(frozen, 0u);
        EXPECT_GT(unreached, map.cells() / 10) << "the wave did not pause early";
        ASSERT_TRUE(m.Resume().ok());
        EXPECT_TRUE(m.complete());
        m.ExportTimes(&resumed);
        ASSERT_EQ(resumed.size(), whole.size());
        EXPECT_EQ(std::memcmp(resumed.data(), whole.data(), whole.size() * sizeof(float)), 0)
            << q << " order " << order << " pass " << pass;
      }
    }
  }
}

}  // namespace
}  // namespace wingman::planner
