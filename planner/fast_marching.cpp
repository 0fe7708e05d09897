#include "planner/fast_marching.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "planner/eikonal_update.h"

#if defined(__SSE4_1__)
#include <immintrin.h>
#endif

namespace wingman::planner {
namespace {

constexpr int32_t kFar = -1;
constexpr int32_t kFrozen = -2;
constexpr int32_t kBlocked = -3;

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

bool FastMarchingOptions::IsValid(std::string* why) const {
  if (order != 1 && order != 2) {
    if (why) *why = "order must be 1 or 2, got " + std::to_string(order);
    return false;
  }
  if (queue != "untidy" && queue != "heap") {
    if (why) *why = "queue must be untidy or heap, got '" + queue + "'";
    return false;
  }
  if (!(bucket_width > 0.0 && bucket_width <= 1.0)) {
    if (why) *why = "bucket_width must be in (0, 1]";
    return false;
  }
  if (!(deadline_ms >= 0.0)) {
    if (why) *why = "deadline_ms must be >= 0";
    return false;
  }
  return true;
}

const char* ToString(FmStatus status) {
  switch (status) {
    case FmStatus::kSuccess: return "success";
    case FmStatus::kInvalidInput: return "invalid input";
    case FmStatus::kNoSource: return "no source";
    case FmStatus::kDeadlineExceeded: return "deadline exceeded";
  }
  return "unknown";
}

void FastMarcher::Resize(int nx, int ny, int nz) {
  if (nx != nx_ || ny != ny_ || nz != nz_ || t_.empty()) {
    nx_ = nx;
    ny_ = ny;
    nz_ = nz;
    // Bricks of 4x4x4 over the padded grid (two blocked cells on each side).
    bx_ = (nx + 4 + 3) / 4;
    by_ = (ny + 4 + 3) / 4;
    bz_ = (nz + 4 + 3) / 4;
    const size_t n = size_t{64} * bx_ * by_ * bz_;
    const int32_t brick_y = 64 * bx_, brick_z = 64 * bx_ * by_;
    neighbour_offset_.assign(64 * 8, 0);
    for (int l = 0; l < 64; ++l) {
      const int lx = l & 3, ly = (l >> 2) & 3, lz = l >> 4;
      int32_t* o = &neighbour_offset_[static_cast<size_t>(l) * 8];
      o[0] = lx > 0 ? -1 : 3 - 64;
      o[1] = lx < 3 ? 1 : 64 - 3;
      o[2] = ly > 0 ? -4 : 12 - brick_y;
      o[3] = ly < 3 ? 4 : brick_y - 12;
      o[4] = lz > 0 ? -16 : 48 - brick_z;
      o[5] = lz < 3 ? 16 : brick_z - 48;
    }
    // Padding: blocked, never reached.
    front_.assign(n, CellFront{kUnreached, kUnreached, kUnreached, kBlockedInvSpeed});
    t_.assign(n, kUnreached);
    tent_.assign(n, -kUnreached);  // padding done; the untidy reset or SetSpeed sets the rest
    times_in_tent_ = false;
    pos_.clear();
    pos_.shrink_to_fit();
    heap_.clear();
    heap_.reserve(4096);
  }
  // Every cell speed 1 (an equal-sized grid: the padding stays blocked).
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) front_[PaddedIndex(i, j, k)].inv_speed = 1.0f;
  max_speed_ = min_speed_ = 1.0f;
  untidy_reset_done_ = false;
  complete_ = true;
}

void FastMarcher::SetSpeed(const float* speed) {
  float vmax = 0.0f, vmin = std::numeric_limits<float>::infinity();
  // A layer of bricks (16 rows of the padded grid) at a time: 1 / F and the tentative time of
  // every cell of those rows (the padding blocked), computed contiguously, then copied brick by
  // brick in memory order, 4 cells (one 64-byte line of records) at a time. (Copying row by
  // row instead writes lines 1 KB apart, which took nearly twice as long.)
  const int px = 4 * bx_;
  row_inv_.assign(static_cast<size_t>(16) * px, kBlockedInvSpeed);
  row_tent_.assign(static_cast<size_t>(16) * px, -kUnreached);
  CellFront* front = front_.data();
  float* tent = tent_.data();
  for (int bk = 0; bk < bz_; ++bk)
    for (int bj = 0; bj < by_; ++bj) {
      for (int l = 0; l < 16; ++l) {
        const int j = 4 * bj + (l & 3) - 2, k = 4 * bk + (l >> 2) - 2;
        float* const inv = row_inv_.data() + static_cast<size_t>(l) * px + 2;
        float* const tent_row = row_tent_.data() + static_cast<size_t>(l) * px + 2;
        if (j < 0 || j >= ny_ || k < 0 || k >= nz_) {  // a padding row: blocked
          std::fill(inv, inv + nx_, kBlockedInvSpeed);
          std::fill(tent_row, tent_row + nx_, -kUnreached);
          continue;
        }
        const float* s = speed + static_cast<int64_t>(nx_) * (j + static_cast<int64_t>(ny_) * k);
        // Branch-free; NaN compares false, so it is blocked. Whole records and the tentative
        // times are written (the untidy wave's start state), so that the wave after a new speed
        // map does not pass over the grid again to reset them (on 280x280x80, 125 MB read and
        // written once less per plan).
        for (int i = 0; i < nx_; ++i) {
          const bool ok = s[i] > 0.0f;
          const float v = ok ? s[i] : 1.0f;
          inv[i] = ok ? 1.0f / v : kBlockedInvSpeed;
          tent_row[i] = ok ? kUnreached : -kUnreached;
          vmax = std::max(vmax, ok ? v : 0.0f);
          vmin = std::min(vmin, ok ? v : std::numeric_limits<float>::infinity());
        }
      }
      for (int bi = 0; bi < bx_; ++bi, front += 64, tent += 64)
        for (int l = 0; l < 16; ++l) {
          const float* const inv = row_inv_.data() + static_cast<size_t>(l) * px + 4 * bi;
          const float* const t4 = row_tent_.data() + static_cast<size_t>(l) * px + 4 * bi;
#if defined(__SSE4_1__)
          const __m128 inf4 = _mm_set1_ps(kUnreached);
          const __m128 f = _mm_loadu_ps(inv);
          float* const r = &front[4 * l].x;
          // Each record (inf, inf, inf, 1 / F): lane 3 from the cell's 1 / F.
          _mm_store_ps(r, _mm_blend_ps(inf4, _mm_shuffle_ps(f, f, 0x00), 8));
          _mm_store_ps(r + 4, _mm_blend_ps(inf4, _mm_shuffle_ps(f, f, 0x55), 8));
          _mm_store_ps(r + 8, _mm_blend_ps(inf4, _mm_shuffle_ps(f, f, 0xAA), 8));
          _mm_store_ps(r + 12, _mm_blend_ps(inf4, _mm_shuffle_ps(f, f, 0xFF), 8));
          _mm_storeu_ps(tent + 4 * l, _mm_loadu_ps(t4));
#else
          for (int x = 0; x < 4; ++x) {
            front[4 * l + x] = CellFront{kUnreached, kUnreached, kUnreached, inv[x]};
            tent[4 * l + x] = t4[x];
          }
#endif
        }
    }
  untidy_reset_done_ = true;
  complete_ = true;
  if (vmax == 0.0f) vmax = vmin = 1.0f;
  max_speed_ = vmax;
  min_speed_ = vmin;
}

void FastMarcher::ExportTimes(std::vector<float>* out) const {
  out->resize(static_cast<size_t>(nx_) * ny_ * nz_);
  float* o = out->data();
  for (int k = 0; k < nz_; ++k)
    for (int j = 0; j < ny_; ++j) {
      const int32_t row = PaddedIndex(-2, j, k);
      for (int i = 0; i < nx_; ++i) {
        const int32_t pi = i + 2;
        *o++ = TimeAt(row + (((pi >> 2) << 6) | (pi & 3)));
      }
    }
}

inline void FastMarcher::Push(int32_t cell, float key) {
  int32_t slot = static_cast<int32_t>(heap_.size());
  heap_.push_back({key, cell});
  Decrease(slot, key);
}

inline void FastMarcher::Decrease(int32_t slot, float key) {
  HeapEntry* h = heap_.data();
  const int32_t cell = h[slot].cell;
  while (slot > 0) {
    const int32_t parent = (slot - 1) >> 1;
    if (h[parent].key <= key) break;
    h[slot] = h[parent];
    pos_[h[slot].cell] = slot;
    slot = parent;
  }
  h[slot] = {key, cell};
  pos_[cell] = slot;
}

inline int32_t FastMarcher::PopMin() {
  HeapEntry* h = heap_.data();
  const int32_t top = h[0].cell;
  const HeapEntry last = h[heap_.size() - 1];
  heap_.pop_back();
  const int32_t n = static_cast<int32_t>(heap_.size());
  if (n > 0) {
    int32_t slot = 0;
    while (true) {
      int32_t child = 2 * slot + 1;
      if (child >= n) break;
      if (child + 1 < n && h[child + 1].key < h[child].key) ++child;
      if (h[child].key >= last.key) break;
      h[slot] = h[child];
      pos_[h[slot].cell] = slot;
      slot = child;
    }
    h[slot] = last;
    pos_[last.cell] = slot;
  }
  return top;
}

FmSummary FastMarcher::Run(const std::vector<FmSource>& sources, const FastMarchingOptions& options,
                           std::vector<int32_t> stop) {
  const auto t0 = Clock::now();
  FmSummary summary;
  std::string why;
  if (!options.IsValid(&why)) {
    summary.message = why;
    return summary;
  }
  if (nx_ <= 0) {
    summary.message = "the grid is empty (call Resize first)";
    return summary;
  }
  heap_.clear();
  seeds_.clear();
  stop_ = std::move(stop);
  stop_next_ = 0;
  complete_ = true;
  run_options_ = options;
  // A rejected wave leaves every time unreached, as a wave that reaches nothing.
  auto reject = [&](FmStatus status, std::string message) {
    std::fill(t_.begin(), t_.end(), kUnreached);
    times_in_tent_ = false;
    summary.status = status;
    summary.message = std::move(message);
    return summary;
  };
  if (sources.empty()) return reject(FmStatus::kNoSource, "no source cell");
  for (const FmSource& s : sources) {
    const std::string where = "source cell (" + std::to_string(s.i) + ", " + std::to_string(s.j) + ", " +
                              std::to_string(s.k) + ")";
    if (s.i < 0 || s.j < 0 || s.k < 0 || s.i >= nx_ || s.j >= ny_ || s.k >= nz_)
      return reject(FmStatus::kInvalidInput, where + " is outside the grid");
    const int32_t c = PaddedIndex(s.i, s.j, s.k);
    if (Blocked(c)) return reject(FmStatus::kInvalidInput, where + " is an obstacle");
    if (!(s.time >= 0.0f) || !std::isfinite(s.time)) {
      return reject(FmStatus::kInvalidInput, where + " has time " + std::to_string(s.time) +
                                                 ": a source time must be finite and >= 0");
    }
    seeds_.push_back({c, s.time + 0.0f});  // -0 becomes +0: the sign bit marks frozen cells
  }
  return options.queue == "heap" ? RunHeap(options, t0) : RunUntidy(options, t0);
}

// The heap queue's start: every time unreached, every free cell far. (The untidy queue clears
// t_ in its own pass; its fallback to the heap, for very uneven speeds, comes here too.)
void FastMarcher::ResetForHeap() {
  std::fill(t_.begin(), t_.end(), kUnreached);
  times_in_tent_ = false;
  const size_t n = front_.size();
  pos_.resize(n);
  for (size_t c = 0; c < n; ++c) pos_[c] = Blocked(static_cast<int32_t>(c)) ? kBlocked : kFar;
}

FmSummary FastMarcher::Resume() {
  if (complete_) {
    FmSummary s;
    s.status = FmStatus::kSuccess;
    s.message = "the wave is complete";
    return s;
  }
  stop_.clear();
  stop_next_ = 0;
  run_options_.deadline_ms = 0.0;
  const auto t0 = Clock::now();
  return heap_wave_ ? MarchHeap(run_options_, t0) : MarchUntidyAndSummarize(run_options_, t0);
}

FmSummary FastMarcher::RunHeap(const FastMarchingOptions& options, Clock::time_point t0) {
  ResetForHeap();
  for (const auto& [c, time] : seeds_) {
    if (pos_[c] >= 0) {
      if (time < heap_[pos_[c]].key) Decrease(pos_[c], time);
    } else {
      Push(c, time);
    }
  }
  heap_wave_ = true;
  return MarchHeap(options, t0);
}

FmSummary FastMarcher::MarchHeap(const FastMarchingOptions& options, Clock::time_point t0) {
  FmSummary summary;
  const int32_t* const table = neighbour_offset_.data();
  const bool second = options.order == 2;
  const bool deadline = options.deadline_ms > 0.0;
  int64_t frozen = 0;
  float* t = t_.data();
  int32_t* pos = pos_.data();
  const bool stopping = !stop_.empty();
  complete_ = false;
  while (!heap_.empty()) {
    if (stopping && (frozen & 63) == 0 && StopReached([pos](int32_t c) { return pos[c] <= kFrozen; })) {
      summary.status = FmStatus::kSuccess;
      summary.frozen = frozen;
      summary.elapsed_ms = MsSince(t0);
      summary.message = "paused: " + std::to_string(frozen) + " cells frozen, the stop cells among them";
      return summary;
    }
    const float key = heap_[0].key;
    const int32_t c = PopMin();
    pos[c] = kFrozen;
    t[c] = key;
    ++frozen;
    if (deadline && (frozen & 4095) == 0 && MsSince(t0) > options.deadline_ms) {
      summary.status = FmStatus::kDeadlineExceeded;
      summary.frozen = frozen;
      summary.elapsed_ms = MsSince(t0);
      summary.message = "deadline of " + std::to_string(options.deadline_ms) + " ms exceeded after " +
                        std::to_string(frozen) + " frozen cells";
      return summary;
    }
    const int32_t* const offsets = eikonal::Offsets(table, c);
    for (int m = 0; m < 6; ++m) {
      const int32_t nb = c + offsets[m];
      const int32_t p = pos[nb];
      if (p < kFar) continue;  // frozen or blocked
      const float f = front_[nb].inv_speed;
      const float cand = second ? eikonal::Update2(t, nb, table, f) : eikonal::Update1(t, nb, table, f);
      if (p == kFar) {
        Push(nb, cand);
      } else if (cand < heap_[p].key) {
        Decrease(p, cand);
      }
    }
  }
  complete_ = true;
  summary.status = FmStatus::kSuccess;
  summary.frozen = frozen;
  summary.elapsed_ms = MsSince(t0);
  summary.message = "success: " + std::to_string(frozen) + " cells frozen";
  return summary;
}

FmSummary FastMarch(int nx, int ny, int nz, const std::vector<float>& speed,
                    const std::vector<FmSource>& sources, const FastMarchingOptions& options,
                    std::vector<float>* times) {
  FastMarcher marcher;
  if (nx <= 0 || ny <= 0 || nz <= 0 ||
      speed.size() != static_cast<size_t>(nx) * static_cast<size_t>(ny) * static_cast<size_t>(nz)) {
    FmSummary s;
    s.message = "speed map size does not match the grid";
    return s;
  }
  marcher.Resize(nx, ny, nz);
  marcher.SetSpeed(speed.data());
  FmSummary s = marcher.Run(sources, options);
  marcher.ExportTimes(times);
  return s;
}

}  // namespace wingman::planner
