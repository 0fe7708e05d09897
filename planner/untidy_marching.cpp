// FastMarcher's untidy narrow band: Yatziv, Bartesaghi & Sapiro (2006), "O(N) implementation of
// the fast marching algorithm". The band is a circular array of FIFO buckets of width
// delta = bucket_width * h / F_max; a cell goes into bucket floor((T~ - base) / delta) of its
// tentative time T~ and is frozen when its bucket comes up, so a step costs O(1) instead of a
// heap's O(log n). Inside a bucket the order is first in, first out rather than by T~, which is
// what makes T differ from the exact order's by at most about one bucket width
// (tests/planner/fast_marching_test.cpp).
//
// Freezing cell c at time T_c updates its six neighbours n with eikonal::Update1 (first order,
// eq. 5.6-5.9) or Update2 (second order). For the first order each cell keeps, in its CellFront
// record, the least frozen time among its two neighbours on each axis:
//
//   front[n].x = min(front[n].x, T_c) for n = the x neighbours of c,  .y the y ones,  .z the z ones
//
// so the update of n reads one 16-byte record (x, y, z, 1/F) instead of the six frozen times
// around it (a 2-cell neighbourhood of c). The minima are exactly the values the six reads would
// give, so T is the same float for float. The arrays are in bricks of 4x4x4 cells
// (FastMarcher::PaddedIndex); a cell's neighbours come from its place in its brick (Offsets).
//
// The first order also keeps T in the tentative array: a frozen cell's entry becomes -T_c (its
// sign bit says frozen, as -inf does for a blocked cell), and Time() reads it back. Freezing then
// writes one array instead of two: on 280x280x80 the frozen-time array is 25 MB of random stores
// (and of resets), which the second order, reading the frozen times of its neighbours, keeps.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "planner/eikonal_update.h"
#include "planner/fast_marching.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace wingman::planner {
namespace {

constexpr float kDone = -std::numeric_limits<float>::infinity();  // tent: frozen or blocked
// Software prefetch, kPrefetchAhead bucket entries ahead, where the wave's arrays exceed
// kPrefetchBytes (a core's L2 cache is 0.5-1 MB). Measured on this machine (best of 18 plans on
// 140x140x40, 9 on 280x280x80, 80 on 70x70x20): the wave 53 -> 36.6 ms (8 ahead: 36.0) and
// 460 -> 393 ms (8 ahead: 404), but 3.48 -> 3.59-3.69 ms (4-16 ahead) on 70x70x20, whose 2.5 MB
// mostly stay in the caches.
constexpr size_t kPrefetchAhead = 16;
constexpr size_t kPrefetchBytes = size_t{4} << 20;
// With the prefetch, the tails of the next kTailBuckets buckets, kTailEntries entries each, are
// prefetched as a bucket starts (a cell at speed 1 goes at most 1 / bucket_width = 20 buckets on).
constexpr size_t kTailBuckets = 24;
constexpr size_t kTailEntries = 64;

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

// The hot loop, on raw arrays with the strides in registers. A cell is queued again only when a
// smaller candidate moves it to an earlier bucket.
template <int kOrder, bool kPrefetch>
int64_t FastMarcher::MarchUntidy(const FastMarchingOptions& options, Clock::time_point t0, bool* timed_out) {
  const int32_t* const table = neighbour_offset_.data();
  const size_t mask = mask_;
  const float base = base_;
  const float inv_delta = static_cast<float>(1.0 / delta_);
  const bool deadline = options.deadline_ms > 0.0;
  float* const __restrict t = t_.data();
  // tent: the tentative time of a far or band cell (+0 or more), kDone (-inf) if blocked, and once
  // frozen -T (first order) or kDone (second order): the sign bit alone tells whether a
  // neighbour can still change (no state array).
  float* const __restrict tent = tent_.data();
  CellFront* const __restrict front = front_.data();
  std::vector<int32_t>* const buckets = buckets_.data();
  int64_t frozen = 0;
  int64_t last = last_bucket_;
#if defined(__AVX2__) && defined(__FMA__)
  const bool vectorize = options.vectorize;
  const __m128 inf4 = _mm_set1_ps(kUnreached);
  const __m256 zero = _mm256_setzero_ps(), half = _mm256_set1_ps(0.5f),
               three = _mm256_set1_ps(3.0f), third = _mm256_set1_ps(1.0f / 3.0f),
               unreached = _mm256_set1_ps(kUnreached), top = _mm256_set1_ps(1.0e9f),
               vbase = _mm256_set1_ps(base), vinv_delta = _mm256_set1_ps(inv_delta);
#endif
  const bool stopping = !stop_.empty();
  int64_t current = next_bucket_;
  for (; current <= last; ++current) {
    std::vector<int32_t>& bucket = buckets[static_cast<size_t>(current) & mask];
    if (kPrefetch) {
      // The next buckets' tails, which this bucket's cells push to: their storage was last used
      // a whole window of buckets ago and is cold, and a store that misses holds up the loop.
      for (size_t b = 1; b <= kTailBuckets; ++b) {
        const std::vector<int32_t>& next = buckets[static_cast<size_t>(current + b) & mask];
        const int32_t* end = next.data() + next.size();
        const size_t room = next.capacity() - next.size();
        for (size_t e = 0; e < kTailEntries && e < room; e += 16) __builtin_prefetch(end + e, 1, 3);
      }
    }
    {
      // A stale entry is a cell that moved to an earlier bucket and was frozen there, so most
      // of a bucket's stale entries are known before it starts: they go in one branch-free
      // pass, and the others keep their order. The loop below skips exactly these cells anyway
      // (and still checks), so T keeps its floats. It then rarely takes its stale branch, which
      // mispredicted often (about 1.4 stale entries per frozen cell), and prefetches only for
      // cells it freezes. Alternated runs: the wave 4.15 -> 3.54 ms (70x70x20), 37.0 -> 31.7 ms
      // (140x140x40) and 467 -> 310 ms (280x280x80), medians of the rounds' best.
      size_t kept = 0;
      for (const int32_t c : bucket) {
        bucket[kept] = c;
        kept += !std::signbit(tent[c]);
      }
      bucket.resize(kept);
    }
    for (size_t q = 0; q < bucket.size(); ++q) {
      const int32_t c = bucket[q];
      if (kPrefetch && q + kPrefetchAhead < bucket.size()) {
        // The records and tentative times that the entry kPrefetchAhead on will read: on grids
        // far larger than the caches the wave waits on memory, not on arithmetic.
        const int32_t e = bucket[q + kPrefetchAhead];
        const int32_t* o = eikonal::Offsets(table, e);
        for (int m = 0; m < 6; ++m) __builtin_prefetch(&front[e + o[m]], 1, 3);
        for (const int32_t n : {e + o[4], e + o[2], e, e + o[3], e + o[5]}) __builtin_prefetch(&tent[n], 1, 3);
      }
      const float tc = tent[c];
      if (std::signbit(tc)) continue;  // a stale duplicate
      if (kOrder == 1) {
        tent[c] = -tc;
      } else {
        tent[c] = kDone;
        t[c] = tc;
      }
      ++frozen;
      // Neighbour m of cell c is c + offset[m]; axis m / 2.
      const int32_t* const offset = eikonal::Offsets(table, c);
#if defined(__AVX2__) && defined(__FMA__)
      // (Bucket numbers in 32-bit lanes: far below 2^29 in any real grid; past that, the scalar
      // loop below takes over.)
      if (kOrder == 1 && vectorize && current < (int64_t{1} << 29)) {
        // The six neighbours at once, in lanes 0-5 of AVX2 vectors (lanes 6 and 7 unused): the
        // branches of the scalar update mispredict about one time in three, which costs more
        // than the update itself. Same formulas and the same float results as eikonal::Update1.
        // T_c lowers axis m / 2 of neighbour m's record (+inf leaves the other lanes as they are).
        const __m128 vtc = _mm_set1_ps(tc);
        const __m128 on_x = _mm_blend_ps(inf4, vtc, 1), on_y = _mm_blend_ps(inf4, vtc, 2),
                     on_z = _mm_blend_ps(inf4, vtc, 4);
        auto lower = [&](int32_t n, __m128 on_axis) {
          float* p = &front[n].x;
          const __m128 r = _mm_min_ps(_mm_load_ps(p), on_axis);
          _mm_store_ps(p, r);
          return r;
        };
        const int32_t n0 = c + offset[0], n1 = c + offset[1], n2 = c + offset[2], n3 = c + offset[3],
                      n4 = c + offset[4], n5 = c + offset[5];
        const __m128 r0 = lower(n0, on_x), r1 = lower(n1, on_x), r2 = lower(n2, on_y),
                     r3 = lower(n3, on_y), r4 = lower(n4, on_z), r5 = lower(n5, on_z);
        // Records to lanes: x, y, z, f = the six records' x, y, z and 1/F in lanes 0-5.
        const __m256 p04 = _mm256_set_m128(r4, r0), p15 = _mm256_set_m128(r5, r1),
                     p2 = _mm256_castps128_ps256(r2), p3 = _mm256_castps128_ps256(r3);
        const __m256 lo01 = _mm256_unpacklo_ps(p04, p15), hi01 = _mm256_unpackhi_ps(p04, p15);
        const __m256 lo23 = _mm256_unpacklo_ps(p2, p3), hi23 = _mm256_unpackhi_ps(p2, p3);
        const __m256 x = _mm256_shuffle_ps(lo01, lo23, 0x44),
                     y = _mm256_shuffle_ps(lo01, lo23, 0xEE);
        const __m256 z = _mm256_shuffle_ps(hi01, hi23, 0x44),
                     f = _mm256_shuffle_ps(hi01, hi23, 0xEE);
        // Lanes 6 and 7 (upper halves of p2, p3: undefined) are masked off by old = kDone there.
        const __m256 old = _mm256_setr_ps(tent[n0], tent[n1], tent[n2], tent[n3], tent[n4], tent[n5], kDone, kDone);
        const __m256 lo = _mm256_min_ps(x, y), hi = _mm256_max_ps(x, y);
        const __m256 a = _mm256_min_ps(lo, z), mid = _mm256_max_ps(lo, z);
        const __m256 b = _mm256_min_ps(mid, hi), d = _mm256_max_ps(mid, hi);
        const __m256 bb = _mm256_sub_ps(b, a), dd = _mm256_sub_ps(d, a);
        // The fused multiply-adds are where GCC contracts the scalar Update1 (-ffp-contract=fast),
        // so that both give the same floats, bit for bit (tests/planner/fast_marching_test.cpp).
        const __m256 bb2 = _mm256_mul_ps(bb, bb);
        // max_ps(q, 0) gives 0 where q is NaN (an unselected lane with b or d unreached).
        const __m256 q2 = _mm256_max_ps(_mm256_fmsub_ps(_mm256_add_ps(f, f), f, bb2), zero);
        const __m256 r2d = _mm256_mul_ps(_mm256_add_ps(bb, _mm256_sqrt_ps(q2)), half);
        const __m256 sum = _mm256_add_ps(bb, dd);
        const __m256 sq = _mm256_fnmadd_ps(f, f, _mm256_fmadd_ps(dd, dd, bb2));
        const __m256 q3 = _mm256_max_ps(_mm256_fmsub_ps(sum, sum, _mm256_mul_ps(sq, three)), zero);
        const __m256 t3 = _mm256_fmadd_ps(_mm256_add_ps(sum, _mm256_sqrt_ps(q3)), third, a);
        const __m256 t23 =
            _mm256_blendv_ps(t3, _mm256_add_ps(a, r2d), _mm256_cmp_ps(r2d, dd, _CMP_LE_OQ));
        const __m256 cand =
            _mm256_blendv_ps(t23, _mm256_add_ps(a, f), _mm256_cmp_ps(f, bb, _CMP_LE_OQ));
        // Ordered: false for NaN and for done cells (-T <= -0 or -inf; a candidate is >= +0).
        const __m256 better = _mm256_cmp_ps(cand, old, _CMP_LT_OQ);
        const int better_bits = _mm256_movemask_ps(better);
        if (better_bits == 0) continue;
        // Bucket numbers, clamped before the conversion (min_ps(x, top) maps NaN to top).
        const __m256i cur = _mm256_set1_epi32(static_cast<int32_t>(current));
        const __m256i bn = _mm256_max_epi32(
            _mm256_cvttps_epi32(_mm256_max_ps(
                _mm256_min_ps(_mm256_mul_ps(_mm256_sub_ps(cand, vbase), vinv_delta), top), zero)),
            cur);
        const __m256i bo = _mm256_max_epi32(
            _mm256_cvttps_epi32(_mm256_max_ps(
                _mm256_min_ps(_mm256_mul_ps(_mm256_sub_ps(old, vbase), vinv_delta), top), zero)),
            cur);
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
          tent[c + offset[m]] = cand_l[m];
        }
        for (; queue_bits; queue_bits &= queue_bits - 1) {
          const int m = __builtin_ctz(queue_bits);
          last = std::max<int64_t>(last, bn_l[m]);
          buckets[static_cast<size_t>(bn_l[m]) & mask].push_back(c + offset[m]);
        }
        continue;
      }
#endif
      for (int m = 0; m < 6; ++m) {
        const int32_t n = c + offset[m];
        CellFront& r = front[n];
        if (kOrder == 1) {
          float& axis = m < 2 ? r.x : m < 4 ? r.y : r.z;
          axis = std::min(axis, tc);
        }
        const float old = tent[n];
        if (std::signbit(old)) continue;  // frozen or blocked
        const float cand = kOrder == 2 ? eikonal::Update2(t, n, table, r.inv_speed)
                                       : eikonal::Update1(r.x, r.y, r.z, r.inv_speed);
        if (cand < old) {
          tent[n] = cand;
          const int64_t bn = std::max(static_cast<int64_t>((cand - base) * inv_delta), current);
          if (old == kUnreached ||
              bn != std::max(static_cast<int64_t>((old - base) * inv_delta), current)) {
            last = std::max(last, bn);
            buckets[static_cast<size_t>(bn) & mask].push_back(n);
          }
        }
      }
    }
    bucket.clear();
    // Between buckets the wave can pause and resume with the same floats.
    if (stopping && StopReached([tent](int32_t c) { return std::signbit(tent[c]); })) break;
    if (deadline && (current & 63) == 0 && MsSince(t0) > options.deadline_ms) {
      *timed_out = true;
      break;
    }
  }
  next_bucket_ = current + 1;
  last_bucket_ = last;
  complete_ = current > last;
  return frozen;
}

FmSummary FastMarcher::RunUntidy(const FastMarchingOptions& options, Clock::time_point t0) {
  // Bucket width delta = bucket_width * h / F_max; a candidate exceeds the cell just frozen by at
  // most h / F_min, so a circular window of h / (F_min delta) + 2 buckets never wraps onto itself.
  const double delta = options.bucket_width / max_speed_;
  const double window = (1.0 / min_speed_) / delta + 2.0;
  if (!(window < double(1 << 22))) return RunHeap(options, t0);  // speeds too uneven for buckets
  size_t nb = 1;
  while (nb < static_cast<size_t>(window)) nb <<= 1;
  if (buckets_.size() < nb) buckets_.resize(nb);
  for (auto& b : buckets_) b.clear();
  delta_ = delta;
  mask_ = nb - 1;
  if (!untidy_reset_done_) {
    // One branch-free pass: every time unreached, no axis minimum yet, and blocked cells
    // (obstacles, padding) start done. (SetSpeed writes the same state: the first wave after it
    // skips this pass.)
    CellFront* front = front_.data();
    float* tent = tent_.data();
    const size_t n = tent_.size();
    for (size_t c = 0; c < n; ++c) tent[c] = front[c].inv_speed < 0.0f ? kDone : kUnreached;
#if defined(__AVX2__)
    const __m128 inf4 = _mm_set1_ps(kUnreached);
    for (size_t c = 0; c < n; ++c)
      _mm_store_ps(&front[c].x, _mm_blend_ps(inf4, _mm_load_ps(&front[c].x), 8));
#else
    for (size_t c = 0; c < n; ++c) front[c].x = front[c].y = front[c].z = kUnreached;
#endif
  }
  untidy_reset_done_ = false;
  // The first order leaves T in tent (TimeAt); the second writes t as cells freeze.
  times_in_tent_ = options.order == 1;
  if (!times_in_tent_) std::fill(t_.begin(), t_.end(), kUnreached);
  // Bucket numbers are relative to the least source time so that they start at 0.
  float base = kUnreached;
  for (const auto& sd : seeds_) base = std::min(base, sd.second);
  base_ = base;
  const size_t mask = mask_;
  last_bucket_ = 0;
  next_bucket_ = 0;
  heap_wave_ = false;
  for (const auto& [c, time] : seeds_) {
    if (time < tent_[c]) {
      tent_[c] = time;
      const int64_t b = static_cast<int64_t>((time - base) / delta);
      last_bucket_ = std::max(last_bucket_, b);
      buckets_[static_cast<size_t>(b) & mask].push_back(c);
    }
  }
  return MarchUntidyAndSummarize(options, t0);
}

FmSummary FastMarcher::MarchUntidyAndSummarize(const FastMarchingOptions& options, Clock::time_point t0) {
  FmSummary summary;
  bool timed_out = false;
  const bool prefetch = front_.size() * (sizeof(CellFront) + 2 * sizeof(float)) > kPrefetchBytes;
  int64_t frozen;
  if (options.order == 2) {
    frozen = prefetch ? MarchUntidy<2, true>(options, t0, &timed_out)
                      : MarchUntidy<2, false>(options, t0, &timed_out);
  } else {
    frozen = prefetch ? MarchUntidy<1, true>(options, t0, &timed_out)
                      : MarchUntidy<1, false>(options, t0, &timed_out);
  }
  summary.frozen = frozen;
  summary.elapsed_ms = MsSince(t0);
  if (timed_out) {
    summary.status = FmStatus::kDeadlineExceeded;
    summary.message = "deadline of " + std::to_string(options.deadline_ms) + " ms exceeded after " +
                      std::to_string(frozen) + " frozen cells";
    return summary;
  }
  summary.status = FmStatus::kSuccess;
  summary.message = (complete_ ? "success: " : "paused: ") + std::to_string(frozen) + " cells frozen";
  return summary;
}

}  // namespace wingman::planner
