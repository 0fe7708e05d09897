// Experience replay (thesis section 4.2.1, algorithm 4.1): a ring buffer of compact float32
// transitions; when full, the oldest transition is overwritten. Options:
//   - n-step returns (Sutton 1988; Hessel et al. 2018): NStepAccumulator turns each environment's
//     one-step transitions into (s_t, a_t, R = sum_k gamma^k r_{t+k}, s_{t+m}, terminal, m), m <= n;
//   - prioritised replay (Schaul et al. 2016, proportional variant, as in Ape-X): P(i) = p_i / sum p,
//     p_i = (|delta_i| + eps)^alpha, sampled through a sum tree, with importance weights
//     w_i = (N P(i))^-beta / max_k w_k.
// Both are off by default (table 4.1 uses a plain uniform buffer of 1,000,000 transitions).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/messages.h"

namespace wingman::learner {

struct ReplayOptions {
  int64_t capacity = 1000000;  // table 4.1: experience buffer length
  int n_step = 3;              // n of the n-step return (1: the one-step target of eq. 4.1;
                               // 3 measured better: 0.87 -> 0.97 held-out goal; thesis preset: 1)
  bool prioritized = false;    // proportional prioritised replay
  double alpha = 0.6;          // priority exponent: p_i = (|delta_i| + eps)^alpha
  double beta0 = 0.4;          // importance-weight exponent at the start, annealed to 1
  double eps = 1e-6;           // keeps every priority above zero
  template <class V>
  void Visit(V& v) {
    v.Field("capacity", capacity, "transitions kept (table 4.1: 1,000,000)", 1, 1e9);
    v.Field("n_step", n_step, "n of the n-step return; 1 = one-step TD target", 1, 32);
    v.Field("prioritized", prioritized, "proportional prioritised replay (Schaul et al. 2016)");
    v.Field("alpha", alpha, "priority exponent p = (|delta| + eps)^alpha", 0.0, 1.0);
    v.Field("beta0", beta0, "importance-weight exponent at the start (annealed to 1)", 0.0, 1.0);
    v.Field("eps", eps, "priority floor added to |delta|", 0.0, 1.0);
  }
};

// A sampled mini-batch. s_j and s'_j share one matrix so the online network can evaluate both
// in one pass (Double DQN needs Q(s, .) and Q(s', .) from the same network).
struct Batch {
  int size = 0;                   // B
  Eigen::MatrixXf states;         // [obs_dim, 2B]: s_j in columns 0..B-1, s'_j in B..2B-1
  std::vector<int32_t> actions;   // [B] a_j
  Eigen::VectorXf rewards;        // [B] r_j (the discounted n-step return when n > 1)
  Eigen::VectorXf terminal;       // [B] 1 if s'_j is terminal (no bootstrap), else 0
  std::vector<int32_t> nsteps;    // [B] steps between s_j and s'_j (the bootstrap is gamma^n)
  Eigen::VectorXf weights;        // [B] importance weights (1 without prioritised replay)
  std::vector<int64_t> indices;   // [B] replay slots, for UpdatePriorities

  void Resize(int obs_dim, int batch_size);
  auto obs() const { return states.leftCols(size); }        // [obs_dim, B]
  auto next_obs() const { return states.rightCols(size); }  // [obs_dim, B]
};

// Sums (and minima) over a power-of-two array of non-negative leaves.
class SumTree {
 public:
  explicit SumTree(int64_t capacity);
  void Set(int64_t i, double value);
  double Get(int64_t i) const { return sum_[leaves_ + i]; }
  double Total() const { return sum_[1]; }
  double Min() const { return min_[1]; }  // minimum over the leaves that were set
  // The leaf i with prefix(i) <= mass < prefix(i) + value(i), for 0 <= mass < Total().
  int64_t Find(double mass) const;
  int64_t memory_bytes() const { return static_cast<int64_t>(2 * sum_.size() * sizeof(double)); }

 private:
  int64_t leaves_;
  std::vector<double> sum_;  // [2 leaves], node k has children 2k, 2k+1; root 1
  std::vector<double> min_;  // same layout, +inf for unset leaves
};

class ReplayBuffer {
 public:
  ReplayBuffer(int obs_dim, const ReplayOptions& options);  // throws std::invalid_argument

  // Stores one transition; returns false (and counts it) if any value is not finite.
  bool Add(std::span<const float> obs, int32_t action, float reward, std::span<const float> next_obs,
           bool terminal, int nsteps = 1);
  // Stores a batch of one-step transitions (as the workers send them). Throws on a shape error;
  // returns the number stored (non-finite transitions are rejected and counted).
  int64_t Add(const TransitionBatch& batch);

  // Draws B transitions: uniformly, or proportionally to priority with importance weights
  // computed with exponent `beta`. Requires size() > 0. Does not allocate once `out` has size B.
  void Sample(int batch_size, double beta, std::mt19937_64& rng, Batch* out) const;
  // Sets the priorities of sampled slots from their new |TD errors| (prioritised replay only).
  void UpdatePriorities(std::span<const int64_t> indices, std::span<const float> td_abs);

  int obs_dim() const { return obs_dim_; }
  int64_t size() const { return size_; }
  int64_t capacity() const { return capacity_; }
  int64_t added() const { return added_; }
  int64_t rejected() const { return rejected_; }
  bool prioritized() const { return tree_ != nullptr; }
  double priority(int64_t slot) const { return tree_ ? tree_->Get(slot) : 1.0; }
  // Bytes reserved for the storage (transitions + sum tree), the figure reported at start-up.
  int64_t memory_bytes() const;
  // The stored transitions, priorities and counters as little-endian bytes (training checkpoints,
  // learner/learner_state.h), and back. Restore throws std::invalid_argument naming the problem
  // when the bytes are malformed, hold a value no Add would store or an action outside
  // [0, num_actions), or were saved from a buffer of another obs_dim or capacity (the buffer is
  // then left empty, or unchanged when the header does not fit).
  std::string Serialize() const;
  void Restore(std::string_view bytes, int32_t num_actions);

 private:
  int obs_dim_;
  int64_t capacity_;
  ReplayOptions options_;
  std::unique_ptr<float[]> obs_;       // [capacity, obs_dim] (left uninitialised until written)
  std::unique_ptr<float[]> next_obs_;  // [capacity, obs_dim]
  std::unique_ptr<int32_t[]> actions_;
  std::unique_ptr<float[]> rewards_;
  std::unique_ptr<uint8_t[]> terminal_;
  std::unique_ptr<uint8_t[]> nsteps_;
  std::unique_ptr<SumTree> tree_;
  double max_priority_ = 1.0;
  int64_t next_ = 0, size_ = 0, added_ = 0, rejected_ = 0;
};

// Turns per-environment one-step transitions into n-step ones. Stream k is environment k; on a
// terminal or truncated step the stream is flushed with shorter returns (m < n steps), which
// bootstrap from the last next state on truncation and not at all on termination.
// The in-process trainer feeds the replay directly; a DDS worker (Ape-X: actors compute the
// n-step returns) feeds its outgoing TransitionBatch through a Sink.
class NStepAccumulator {
 public:
  // Receives each finished transition: (s_t, a_t, R, s_{t+m}, terminal, m).
  using Sink = std::function<void(std::span<const float> obs, int32_t action, float ret,
                                  std::span<const float> next_obs, bool terminal, int m)>;
  NStepAccumulator(int streams, int n, double gamma, int obs_dim);
  void Push(int stream, std::span<const float> obs, int32_t action, float reward,
            std::span<const float> next_obs, bool terminal, bool truncated, ReplayBuffer* replay);
  void Push(int stream, std::span<const float> obs, int32_t action, float reward,
            std::span<const float> next_obs, bool terminal, bool truncated, const Sink& sink);
  int n() const { return n_; }

 private:
  void Emit(int stream, int first, std::span<const float> next_obs, bool terminal,
            const Sink& sink);
  int n_, obs_dim_;
  double gamma_;
  std::vector<float> obs_;        // [streams, n, obs_dim] ring of pending states
  std::vector<int32_t> actions_;  // [streams, n]
  std::vector<float> rewards_;    // [streams, n]
  std::vector<int> head_, count_; // [streams] ring start, pending count
};

}  // namespace wingman::learner
