// Fast Marching solver of the Eikonal equation |grad T| * F = 1 on a 3D voxel grid
// (thesis eq. 5.1-5.9; Sethian 1996).
//
// Cells are frozen (their arrival time T is final), in the narrow band (a tentative T, kept in a
// binary min-heap with a position index so that a smaller candidate is a decrease-key), or unknown
// (T = +inf). Each step freezes the band cell of least T and updates its six neighbours with the
// upwind finite-difference solution of
//
//   sum over axes of max((T - T_axis) / h, 0)^2 = 1 / F^2                       (eq. 5.6-5.9)
//
// where T_axis is the smaller frozen neighbour on that axis (first order), or, with order 2, the
// second-order one-sided stencil (3T - 4T1 + T2) / 2h where both upwind neighbours are frozen and
// monotone. Cells of speed F <= 0 are obstacles: never reached (T = +inf). Several sources, each
// with its own initial time, may be given. Indices are int32, arithmetic is float (first order) or
// double (second order), the grid is padded by two blocked cells so that no step checks bounds,
// and the work arrays are in bricks of 4x4x4 cells (PaddedIndex).
//
// Two narrow-band queues:
//   heap    the exact FMM order: a binary min-heap with a position index (decrease-key).
//   untidy  Yatziv, Bartesaghi & Sapiro (2006), "O(N) implementation of the fast marching
//           algorithm": a circular array of FIFO buckets of width bucket_width / F_max; a cell is
//           frozen when its bucket comes up. O(1) per cell instead of O(log n); the order differs
//           from the exact one only inside a bucket, so T differs from the heap's by at most about
//           one bucket width (asserted in tests/planner/fast_marching_test.cpp). The default;
//           in untidy_marching.cpp, with its memory layout (a per-cell record of the axis minima)
//           and prefetching. The heap and the Eikonal update are in fast_marching.cpp and
//           eikonal_update.h.
//
// Early stop: FMM freezes cells in increasing T and a frozen time is final, so a wave may stop
// once a given set of cells is frozen (FM² needs T only downhill of its start) and Resume() later
// completes it with the same floats as one uninterrupted wave.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "planner/huge_page_allocator.h"

namespace wingman::planner {

inline constexpr float kUnreached = std::numeric_limits<float>::infinity();

struct FastMarchingOptions {
  int order = 1;             // 1: first-order upwind; 2: second order where the stencil allows
  double deadline_ms = 0.0;  // 0: none; else stop with kDeadlineExceeded after this long
  std::string queue = "untidy";  // "untidy" (O(1) buckets) or "heap" (exact order)
  double bucket_width = 0.05;    // untidy: bucket width, in units of h / F_max
  bool vectorize = true;         // untidy, first order: the AVX2 update where the CPU has it

  template <class V>
  void Visit(V& v) {
    v.Field("order", order, "finite-difference order of the Eikonal update (1 or 2)", 1, 2);
    v.Field("deadline_ms", deadline_ms, "stop a wave after this many ms (0: no deadline)", 0.0, 1e9);
    v.Choice("queue", queue, "narrow-band queue: untidy (O(1) buckets) or heap (exact order)", {"untidy", "heap"});
    v.Field("bucket_width", bucket_width, "untidy queue: bucket width in units of h / F_max", 1e-4, 1.0);
    v.Field("vectorize", vectorize, "untidy, first order: update a cell's six neighbours in one AVX2 vector (same floats as the scalar update)");
  }
  bool IsValid(std::string* why) const;
};

enum class FmStatus { kSuccess, kInvalidInput, kNoSource, kDeadlineExceeded };
const char* ToString(FmStatus status);

struct FmSummary {
  FmStatus status = FmStatus::kInvalidInput;
  std::string message;
  int64_t frozen = 0;        // cells whose arrival time is final
  double elapsed_ms = 0.0;
  bool ok() const { return status == FmStatus::kSuccess; }
};

struct FmSource {
  int i = 0, j = 0, k = 0;
  float time = 0.0f;
};

// A reusable solver: its padded work arrays are allocated once per grid size.
class FastMarcher {
 public:
  // Sets the grid size (cells) and clears the speed map (every cell speed 1).
  void Resize(int nx, int ny, int nz);
  // Speed per cell (x fastest, nx*ny*nz values); <= 0 or NaN marks an obstacle.
  void SetSpeed(const float* speed);
  // Runs one wave from `sources` (sources in obstacles or outside are an error). With `stop`
  // cells (PaddedIndex), the wave pauses once each of them is frozen or blocked (complete() is
  // then false); cells not yet frozen read kUnreached until Resume().
  FmSummary Run(const std::vector<FmSource>& sources, const FastMarchingOptions& options = {},
                std::vector<int32_t> stop = {});
  // Completes a paused wave (no deadline); a no-op on a complete one.
  FmSummary Resume();
  bool complete() const { return complete_; }
  // Cell (PaddedIndex) frozen or blocked: its Time is final.
  bool Settled(int32_t c) const { return Blocked(c) || TimeAt(c) != kUnreached; }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  // Arrival time of cell (i, j, k) after Run (kUnreached when not reached). Bounds are not checked
  // beyond the two-cell padding: any i in [-2, nx + 1] is valid and padding reads kUnreached.
  float Time(int i, int j, int k) const { return TimeAt(PaddedIndex(i, j, k)); }
  // Copies the arrival times into an unpadded array (x fastest).
  void ExportTimes(std::vector<float>* out) const;

  // The index of cell (i, j, k) in the work arrays: the padded grid (two blocked cells on every
  // side, rounded up to whole bricks) in bricks of 4x4x4 cells, x fastest within a brick and
  // between bricks. A front's six neighbours then mostly lie in its own brick (1 KB of records,
  // 256 bytes of times), where the row order puts a z neighbour a whole plane away.
  int32_t PaddedIndex(int i, int j, int k) const {
    const int32_t pi = i + 2, pj = j + 2, pk = k + 2;
    const int32_t brick = (pi >> 2) + bx_ * ((pj >> 2) + by_ * (pk >> 2));
    return (brick << 6) | ((pk & 3) << 4) | ((pj & 3) << 2) | (pi & 3);
  }
  // Neighbour m of cell c (m = 0..5: -x, +x, -y, +y, -z, +z; axis m / 2) is c + Offsets(c)[m].
  const int32_t* Offsets(int32_t c) const { return &neighbour_offset_[static_cast<size_t>(c & 63) * 8]; }

 private:
  struct HeapEntry {
    float key;
    int32_t cell;
  };
  // What a neighbour update reads of a cell, in one 16-byte record: the least frozen time among
  // its two neighbours on each axis (kUnreached while neither is frozen; kept by the untidy
  // queue only) and its 1 / F (kBlockedInvSpeed for obstacles and padding). Freezing a cell
  // lowers one axis of each of its six neighbours, so that the update of a neighbour reads one
  // record instead of the six frozen times around it.
  struct alignas(16) CellFront {
    float x, y, z;
    float inv_speed;
  };
  static constexpr float kBlockedInvSpeed = -1.0f;
  bool Blocked(int32_t c) const { return front_[c].inv_speed < 0.0f; }
  // A first-order untidy wave leaves T in tent_: -T where frozen (the sign bit set, -inf for a
  // blocked cell), a positive tentative time or +inf elsewhere; t_ is then not written.
  float TimeAt(int32_t c) const {
    if (!times_in_tent_) return t_[c];
    const float v = tent_[c];
    return std::signbit(v) && v != -std::numeric_limits<float>::infinity() ? -v : kUnreached;
  }
  void ResetForHeap();
  FmSummary RunHeap(const FastMarchingOptions& options, std::chrono::steady_clock::time_point t0);
  FmSummary MarchHeap(const FastMarchingOptions& options, std::chrono::steady_clock::time_point t0);
  FmSummary RunUntidy(const FastMarchingOptions& options, std::chrono::steady_clock::time_point t0);
  FmSummary MarchUntidyAndSummarize(const FastMarchingOptions& options, std::chrono::steady_clock::time_point t0);
  template <int kOrder, bool kPrefetch>
  int64_t MarchUntidy(const FastMarchingOptions& options, std::chrono::steady_clock::time_point t0, bool* timed_out);
  // The stop cells all settled (checked from the first unsettled one on: settling is final).
  template <class IsSettled>
  bool StopReached(IsSettled settled) {
    while (stop_next_ < stop_.size() && settled(stop_[stop_next_])) ++stop_next_;
    return stop_next_ == stop_.size();
  }
  void Push(int32_t cell, float key);
  void Decrease(int32_t slot, float key);
  int32_t PopMin();

  int nx_ = 0, ny_ = 0, nz_ = 0;
  int32_t bx_ = 0, by_ = 0, bz_ = 0;  // bricks per axis of the padded grid
  // Per position in a brick (c & 63), the offsets of the six neighbours (8 per row, 2 unused).
  std::vector<int32_t> neighbour_offset_;
  std::vector<float> row_inv_, row_tent_;  // SetSpeed: one padded row of 1 / F and tentative times
  HugeVector<CellFront> front_;  // padded
  HugeVector<float> t_;          // frozen times (kUnreached until frozen), padded
  HugeVector<int32_t> pos_;      // heap only (allocated by its first wave): slot, kFar, kFrozen, kBlocked
  std::vector<HeapEntry> heap_;
  std::vector<std::pair<int32_t, float>> seeds_;
  std::vector<std::vector<int32_t>> buckets_;
  int64_t last_bucket_ = 0;
  // The untidy wave's state between Run and Resume: the next bucket, the bucket width, the mask
  // of the circular window and the base time.
  int64_t next_bucket_ = 0;
  double delta_ = 1.0;
  size_t mask_ = 0;
  float base_ = 0.0f;
  std::vector<int32_t> stop_;  // pause once these cells are settled (empty: run to the end)
  size_t stop_next_ = 0;
  bool complete_ = true;
  bool heap_wave_ = false;       // the paused wave is the heap's
  FastMarchingOptions run_options_;
  // SetSpeed also wrote the untidy wave's start state (axis minima unreached, tent reset), so the
  // next untidy wave skips its reset pass over the grid.
  bool untidy_reset_done_ = false;
  HugeVector<float> tent_;       // untidy: tentative times, padded; -T or -inf once frozen, -inf if blocked
  bool times_in_tent_ = false;   // T is in tent_ (TimeAt), not in t_
  float max_speed_ = 1.0f, min_speed_ = 1.0f;
};

// One-shot helper: arrival times (x fastest) for a speed map and sources.
FmSummary FastMarch(int nx, int ny, int nz, const std::vector<float>& speed,
                    const std::vector<FmSource>& sources, const FastMarchingOptions& options,
                    std::vector<float>* times);

}  // namespace wingman::planner
