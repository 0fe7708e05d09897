#include "planner/fast_marching.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace wingman::planner {
namespace {

constexpr int32_t kFar = -1;
constexpr int32_t kFrozen = -2;
constexpr int32_t kBlocked = -3;
constexpr float kDone = -std::numeric_limits<float>::infinity();  // untidy: frozen or blocked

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
  if (nx == nx_ && ny == ny_ && nz == nz_ && !t_.empty()) {
    // Same size: only the speeds change (SetSpeed overwrites every cell; the padding stays).
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const int32_t row = PaddedIndex(0, j, k);
        std::fill(inv_speed_.begin() + row, inv_speed_.begin() + row + nx, 1.0f);
        std::fill(blocked_.begin() + row, blocked_.begin() + row + nx, 0);
      }
    max_speed_ = min_speed_ = 1.0f;
    return;
  }
  nx_ = nx;
  ny_ = ny;
  nz_ = nz;
  sx_ = nx + 4;
  sy_ = ny + 4;
  sz_ = nz + 4;
  const size_t n = static_cast<size_t>(sx_) * sy_ * sz_;
  inv_speed_.assign(n, 0.0f);
  blocked_.assign(n, 1);
  t_.assign(n, kUnreached);
  pos_.assign(n, kBlocked);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int32_t row = PaddedIndex(0, j, k);
      std::fill(inv_speed_.begin() + row, inv_speed_.begin() + row + nx, 1.0f);
      std::fill(blocked_.begin() + row, blocked_.begin() + row + nx, 0);
    }
  heap_.clear();
  heap_.reserve(4096);
  tent_.assign(n, kUnreached);
  max_speed_ = min_speed_ = 1.0f;
}

void FastMarcher::SetSpeed(const float* speed) {
  float vmax = 0.0f, vmin = std::numeric_limits<float>::infinity();
  for (int k = 0; k < nz_; ++k)
    for (int j = 0; j < ny_; ++j) {
      const float* s = speed + static_cast<int64_t>(nx_) * (j + static_cast<int64_t>(ny_) * k);
      const int32_t row = PaddedIndex(0, j, k);
      float* inv = inv_speed_.data() + row;
      uint8_t* blocked = blocked_.data() + row;
      // Branch-free so that it vectorises; NaN compares false, so it is blocked.
      for (int i = 0; i < nx_; ++i) {
        const bool ok = s[i] > 0.0f;
        const float v = ok ? s[i] : 1.0f;
        inv[i] = ok ? 1.0f / v : 0.0f;
        blocked[i] = ok ? 0 : 1;
        vmax = std::max(vmax, ok ? v : 0.0f);
        vmin = std::min(vmin, ok ? v : std::numeric_limits<float>::infinity());
      }
    }
  if (vmax == 0.0f) vmax = vmin = 1.0f;
  max_speed_ = vmax;
  min_speed_ = vmin;
}

void FastMarcher::ExportTimes(std::vector<float>* out) const {
  out->resize(static_cast<size_t>(nx_) * ny_ * nz_);
  float* o = out->data();
  for (int k = 0; k < nz_; ++k)
    for (int j = 0; j < ny_; ++j) {
      const float* row = t_.data() + PaddedIndex(0, j, k);
      std::copy(row, row + nx_, o);
      o += nx_;
    }
}

namespace {

// The first-order upwind update of cell c from its frozen neighbours (kUnreached elsewhere):
// the three axis minima sorted (a <= b <= d), one, two or three dimensions, solved relative to a.
inline float Update1(const float* t, const float* inv_speed, int32_t c, int32_t sy, int32_t sz) {
  const float x = std::min(t[c - 1], t[c + 1]);
  const float y = std::min(t[c - sy], t[c + sy]);
  const float z = std::min(t[c - sz], t[c + sz]);
  const float lo = std::min(x, y), hi = std::max(x, y);
  const float a = std::min(lo, z);
  const float mid = std::max(lo, z);
  const float b = std::min(mid, hi), d = std::max(mid, hi);
  const float f = inv_speed[c];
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

}  // namespace

// Second order (Sethian): where both upwind neighbours on an axis are frozen and T2 <= T1, that
// axis contributes (9/4) (T - (4 T1 - T2) / 3)^2, else (T - T1)^2.
inline float FastMarcher::Solve2(int32_t c) const {
  const float* t = t_.data();
  const int32_t strides[3] = {1, sx_, sx_ * sy_};
  double wa[3], wb[3];
  int n = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int32_t s = strides[axis];
    const float lo = t[c - s], hi = t[c + s];
    int32_t dir;
    float t1;
    if (lo <= hi) {
      dir = -s;
      t1 = lo;
    } else {
      dir = s;
      t1 = hi;
    }
    if (t1 == kUnreached) continue;
    const float t2 = t[c + 2 * dir];
    if (t2 <= t1) {
      wa[n] = 2.25;
      wb[n] = (4.0 * t1 - t2) / 3.0;
    } else {
      wa[n] = 1.0;
      wb[n] = t1;
    }
    ++n;
  }
  // sort by wb
  for (int x = 1; x < n; ++x)
    for (int y = x; y > 0 && wb[y] < wb[y - 1]; --y) {
      std::swap(wb[y], wb[y - 1]);
      std::swap(wa[y], wa[y - 1]);
    }
  const double f = inv_speed_[c];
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

FmSummary FastMarcher::Run(const std::vector<FmSource>& sources, const FastMarchingOptions& options) {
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
  // A rejected wave leaves every time unreached, as a wave that reaches nothing.
  auto reject = [&](FmStatus status, std::string message) {
    std::fill(t_.begin(), t_.end(), kUnreached);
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
    if (blocked_[c]) return reject(FmStatus::kInvalidInput, where + " is an obstacle");
    seeds_.push_back({c, s.time});
  }
  return options.queue == "heap" ? RunHeap(options, t0) : RunUntidy(options, t0);
}

// The heap queue's start: every time unreached, every free cell far. (The untidy queue clears
// t_ in its pass over tent_; its fallback to the heap, for very uneven speeds, comes here too.)
void FastMarcher::ResetForHeap() {
  std::fill(t_.begin(), t_.end(), kUnreached);
  const size_t n = pos_.size();
  for (size_t c = 0; c < n; ++c) pos_[c] = blocked_[c] ? kBlocked : kFar;
}

FmSummary FastMarcher::RunHeap(const FastMarchingOptions& options, Clock::time_point t0) {
  FmSummary summary;
  ResetForHeap();
  for (const auto& [c, time] : seeds_) {
    if (pos_[c] >= 0) {
      if (time < heap_[pos_[c]].key) Decrease(pos_[c], time);
    } else {
      Push(c, time);
    }
  }
  const int32_t sy = sx_, sz = sx_ * sy_;
  const int32_t offsets[6] = {-1, 1, -sy, sy, -sz, sz};
  const bool second = options.order == 2;
  const bool deadline = options.deadline_ms > 0.0;
  int64_t frozen = 0;
  float* t = t_.data();
  int32_t* pos = pos_.data();
  while (!heap_.empty()) {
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
    for (int m = 0; m < 6; ++m) {
      const int32_t nb = c + offsets[m];
      const int32_t p = pos[nb];
      if (p < kFar) continue;  // frozen or blocked
      const float cand = second ? Solve2(nb) : Update1(t, inv_speed_.data(), nb, sy, sz);
      if (p == kFar) {
        Push(nb, cand);
      } else if (cand < heap_[p].key) {
        Decrease(p, cand);
      }
    }
  }
  summary.status = FmStatus::kSuccess;
  summary.frozen = frozen;
  summary.elapsed_ms = MsSince(t0);
  summary.message = "success: " + std::to_string(frozen) + " cells frozen";
  return summary;
}

// The untidy queue's hot loop, on raw arrays with the strides in registers. A cell is queued
// again only when a smaller candidate moves it to an earlier bucket.
template <int kOrder>
int64_t FastMarcher::MarchUntidy(const FastMarchingOptions& options, Clock::time_point t0, double delta,
                                 size_t mask, float base, bool* timed_out) {
  const int32_t sy = sx_, sz = sx_ * sy_;
  const float inv_delta = static_cast<float>(1.0 / delta);
  const bool deadline = options.deadline_ms > 0.0;
  float* const __restrict t = t_.data();
  // tent: the tentative time of a far or band cell, kDone (-inf) once frozen or if blocked, so
  // one load and one compare tell whether a neighbour can still change (no state array).
  float* const __restrict tent = tent_.data();
  const float* const __restrict inv_speed = inv_speed_.data();
  std::vector<int32_t>* const buckets = buckets_.data();
  int64_t frozen = 0;
  int64_t last = last_bucket_;
#if defined(__AVX2__) && defined(__FMA__)
  const bool vectorize = options.vectorize;
  // Lane m holds neighbour m of the frozen cell: c - 1, c + 1, c - sy, c + sy, c - sz, c + sz.
  const __m256 lanes = _mm256_castsi256_ps(_mm256_setr_epi32(-1, -1, -1, -1, -1, -1, 0, 0));
  const __m256 zero = _mm256_setzero_ps(), half = _mm256_set1_ps(0.5f), three = _mm256_set1_ps(3.0f),
               third = _mm256_set1_ps(1.0f / 3.0f), unreached = _mm256_set1_ps(kUnreached),
               top = _mm256_set1_ps(1.0e9f), vbase = _mm256_set1_ps(base),
               vinv_delta = _mm256_set1_ps(inv_delta);
#endif
  for (int64_t current = 0; current <= last; ++current) {
    std::vector<int32_t>& bucket = buckets[static_cast<size_t>(current) & mask];
    for (size_t q = 0; q < bucket.size(); ++q) {
      const int32_t c = bucket[q];
      const float tc = tent[c];
      if (tc == kDone) continue;  // a stale duplicate
      tent[c] = kDone;
      t[c] = tc;
      ++frozen;
      const int32_t nbs[6] = {c - 1, c + 1, c - sy, c + sy, c - sz, c + sz};
#if defined(__AVX2__) && defined(__FMA__)
      // (Bucket numbers in 32-bit lanes: far below 2^29 in any real grid; past that, the scalar
      // loop below takes over.)
      if (kOrder == 1 && vectorize && current < (int64_t{1} << 29)) {
        // The six neighbours at once, in the lanes of one AVX2 vector (lanes 6 and 7 unused):
        // the branches of the scalar update mispredict about one time in three, which costs
        // more than the update itself. Same formulas and the same float results as Update1.
        // Scalar loads (faster here than eight gathers), the axis minima formed per lane.
        auto axis_min = [&](int32_t o) {
          return _mm256_setr_ps(std::min(t[c - 1 - o], t[c - 1 + o]), std::min(t[c + 1 - o], t[c + 1 + o]),
                                std::min(t[c - sy - o], t[c - sy + o]), std::min(t[c + sy - o], t[c + sy + o]),
                                std::min(t[c - sz - o], t[c - sz + o]), std::min(t[c + sz - o], t[c + sz + o]),
                                0.0f, 0.0f);
        };
        const __m256 f = _mm256_setr_ps(inv_speed[c - 1], inv_speed[c + 1], inv_speed[c - sy], inv_speed[c + sy],
                                        inv_speed[c - sz], inv_speed[c + sz], 0.0f, 0.0f);
        const __m256 old = _mm256_setr_ps(tent[c - 1], tent[c + 1], tent[c - sy], tent[c + sy], tent[c - sz],
                                          tent[c + sz], kDone, kDone);
        const __m256 x = axis_min(1), y = axis_min(sy), z = axis_min(sz);
        const __m256 lo = _mm256_min_ps(x, y), hi = _mm256_max_ps(x, y);
        const __m256 a = _mm256_min_ps(lo, z), mid = _mm256_max_ps(lo, z);
        const __m256 b = _mm256_min_ps(mid, hi), d = _mm256_max_ps(mid, hi);
        const __m256 bb = _mm256_sub_ps(b, a), dd = _mm256_sub_ps(d, a);
        // The fused multiply-adds are where GCC contracts the scalar Update1 (-ffp-contract=fast),
        // so that both give the same floats, bit for bit (tests/planner/fast_marching_test.cpp).
        const __m256 bb2 = _mm256_mul_ps(bb, bb);
        // max_ps(q, 0) gives 0 where q is NaN (an unselected lane with b or d unreached).
        const __m256 q2 = _mm256_max_ps(_mm256_fmsub_ps(_mm256_add_ps(f, f), f, bb2), zero);
        const __m256 r2 = _mm256_mul_ps(_mm256_add_ps(bb, _mm256_sqrt_ps(q2)), half);
        const __m256 sum = _mm256_add_ps(bb, dd);
        const __m256 sq = _mm256_fnmadd_ps(f, f, _mm256_fmadd_ps(dd, dd, bb2));
        const __m256 q3 = _mm256_max_ps(_mm256_fmsub_ps(sum, sum, _mm256_mul_ps(sq, three)), zero);
        const __m256 t3 = _mm256_fmadd_ps(_mm256_add_ps(sum, _mm256_sqrt_ps(q3)), third, a);
        const __m256 t23 = _mm256_blendv_ps(t3, _mm256_add_ps(a, r2), _mm256_cmp_ps(r2, dd, _CMP_LE_OQ));
        const __m256 cand = _mm256_blendv_ps(t23, _mm256_add_ps(a, f), _mm256_cmp_ps(f, bb, _CMP_LE_OQ));
        // Ordered: false for NaN and for done cells (-inf); lanes 6 and 7 masked off.
        const __m256 better = _mm256_and_ps(_mm256_cmp_ps(cand, old, _CMP_LT_OQ), lanes);
        const int better_bits = _mm256_movemask_ps(better);
        if (better_bits == 0) continue;
        // Bucket numbers, clamped before the conversion (min_ps(x, top) maps NaN to top).
        const __m256i cur = _mm256_set1_epi32(static_cast<int32_t>(current));
        const __m256i bn = _mm256_max_epi32(
            _mm256_cvttps_epi32(_mm256_max_ps(_mm256_min_ps(
                _mm256_mul_ps(_mm256_sub_ps(cand, vbase), vinv_delta), top), zero)), cur);
        const __m256i bo = _mm256_max_epi32(
            _mm256_cvttps_epi32(_mm256_max_ps(_mm256_min_ps(
                _mm256_mul_ps(_mm256_sub_ps(old, vbase), vinv_delta), top), zero)), cur);
        const __m256 fresh = _mm256_cmp_ps(old, unreached, _CMP_EQ_OQ);
        const __m256 moved = _mm256_castsi256_ps(
            _mm256_xor_si256(_mm256_cmpeq_epi32(bn, bo), _mm256_set1_epi32(-1)));
        int queue_bits = _mm256_movemask_ps(_mm256_and_ps(better, _mm256_or_ps(fresh, moved)));
        alignas(32) float cand_l[8];
        alignas(32) int32_t bn_l[8];
        _mm256_store_ps(cand_l, cand);
        _mm256_store_si256(reinterpret_cast<__m256i*>(bn_l), bn);
        for (int bits = better_bits; bits; bits &= bits - 1) {
          const int m = __builtin_ctz(bits);
          tent[nbs[m]] = cand_l[m];
        }
        for (; queue_bits; queue_bits &= queue_bits - 1) {
          const int m = __builtin_ctz(queue_bits);
          last = std::max<int64_t>(last, bn_l[m]);
          buckets[static_cast<size_t>(bn_l[m]) & mask].push_back(nbs[m]);
        }
        continue;
      }
#endif
      for (int m = 0; m < 6; ++m) {
        const int32_t n = nbs[m];
        const float old = tent[n];
        if (old == kDone) continue;  // frozen or blocked
        const float cand = kOrder == 2 ? Solve2(n) : Update1(t, inv_speed, n, sy, sz);
        if (cand < old) {
          tent[n] = cand;
          const int64_t bn = std::max(static_cast<int64_t>((cand - base) * inv_delta), current);
          if (old == kUnreached || bn != std::max(static_cast<int64_t>((old - base) * inv_delta), current)) {
            last = std::max(last, bn);
            buckets[static_cast<size_t>(bn) & mask].push_back(n);
          }
        }
      }
    }
    bucket.clear();
    if (deadline && (current & 63) == 0 && MsSince(t0) > options.deadline_ms) {
      *timed_out = true;
      break;
    }
  }
  return frozen;
}

FmSummary FastMarcher::RunUntidy(const FastMarchingOptions& options, Clock::time_point t0) {
  FmSummary summary;
  // Bucket width delta = bucket_width * h / F_max; a candidate exceeds the cell just frozen by at
  // most h / F_min, so a circular window of h / (F_min delta) + 2 buckets never wraps onto itself.
  const double delta = options.bucket_width / max_speed_;
  const double window = (1.0 / min_speed_) / delta + 2.0;
  if (!(window < double(1 << 22))) return RunHeap(options, t0);  // speeds too uneven for buckets
  size_t nb = 1;
  while (nb < static_cast<size_t>(window)) nb <<= 1;
  if (buckets_.size() < nb) buckets_.resize(nb);
  for (auto& b : buckets_) b.clear();
  const size_t mask = nb - 1;
  {
    // One branch-free pass over both arrays (it vectorises): every time unreached, and blocked
    // cells (obstacles, padding) start done.
    const uint8_t* blocked = blocked_.data();
    float* tent = tent_.data();
    float* t = t_.data();
    const size_t n = tent_.size();
    for (size_t c = 0; c < n; ++c) {
      t[c] = kUnreached;
      tent[c] = blocked[c] ? kDone : kUnreached;
    }
  }
  // Bucket numbers are relative to the least source time so that they start at 0.
  float base = kUnreached;
  for (const auto& sd : seeds_) base = std::min(base, sd.second);
  last_bucket_ = 0;
  for (const auto& [c, time] : seeds_) {
    if (time < tent_[c]) {
      tent_[c] = time;
      const int64_t b = static_cast<int64_t>((time - base) / delta);
      last_bucket_ = std::max(last_bucket_, b);
      buckets_[static_cast<size_t>(b) & mask].push_back(c);
    }
  }
  bool timed_out = false;
  const int64_t frozen = options.order == 2 ? MarchUntidy<2>(options, t0, delta, mask, base, &timed_out)
                                            : MarchUntidy<1>(options, t0, delta, mask, base, &timed_out);
  summary.frozen = frozen;
  summary.elapsed_ms = MsSince(t0);
  if (timed_out) {
    summary.status = FmStatus::kDeadlineExceeded;
    summary.message = "deadline of " + std::to_string(options.deadline_ms) + " ms exceeded after " +
                      std::to_string(frozen) + " frozen cells";
    return summary;
  }
  summary.status = FmStatus::kSuccess;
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
