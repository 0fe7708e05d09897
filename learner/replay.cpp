#include "learner/replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace wingman::learner {
namespace {

bool AllFinite(std::span<const float> v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

void Batch::Resize(int obs_dim, int batch_size) {
  size = batch_size;
  if (states.rows() != obs_dim || states.cols() != 2 * batch_size) states.resize(obs_dim, 2 * batch_size);
  actions.resize(batch_size);
  rewards.resize(batch_size);
  terminal.resize(batch_size);
  nsteps.resize(batch_size);
  weights.resize(batch_size);
  indices.resize(batch_size);
}

// ---- sum tree ------------------------------------------------------------------------------------

SumTree::SumTree(int64_t capacity) {
  leaves_ = 1;
  while (leaves_ < capacity) leaves_ *= 2;
  sum_.assign(2 * leaves_, 0.0);
  min_.assign(2 * leaves_, std::numeric_limits<double>::infinity());
}

void SumTree::Set(int64_t i, double value) {
  int64_t k = leaves_ + i;
  sum_[k] = value;
  min_[k] = value;
  for (k /= 2; k >= 1; k /= 2) {
    sum_[k] = sum_[2 * k] + sum_[2 * k + 1];
    min_[k] = std::min(min_[2 * k], min_[2 * k + 1]);
  }
}

int64_t SumTree::Find(double mass) const {
  int64_t k = 1;
  while (k < leaves_) {
    const int64_t left = 2 * k;
    if (mass < sum_[left] || sum_[left + 1] <= 0.0) {
      k = left;
    } else {
      mass -= sum_[left];
      k = left + 1;
    }
  }
  return k - leaves_;
}

// ---- replay buffer -------------------------------------------------------------------------------

ReplayBuffer::ReplayBuffer(int obs_dim, const ReplayOptions& options)
    : obs_dim_(obs_dim), capacity_(options.capacity), options_(options) {
  if (obs_dim < 1) throw std::invalid_argument("replay: obs_dim must be >= 1, got " + std::to_string(obs_dim));
  if (capacity_ < 1) {
    throw std::invalid_argument("replay.capacity must be >= 1, got " + std::to_string(capacity_));
  }
  if (options.n_step < 1 || options.n_step > 255) {
    throw std::invalid_argument("replay.n_step must be in [1, 255], got " + std::to_string(options.n_step));
  }
  const size_t n = static_cast<size_t>(capacity_) * obs_dim;
  obs_.reset(new float[n]);  // not value-initialised: pages are touched only when written
  next_obs_.reset(new float[n]);
  actions_.reset(new int32_t[capacity_]);
  rewards_.reset(new float[capacity_]);
  terminal_.reset(new uint8_t[capacity_]);
  nsteps_.reset(new uint8_t[capacity_]);
  if (options.prioritized) tree_ = std::make_unique<SumTree>(capacity_);
}

int64_t ReplayBuffer::memory_bytes() const {
  const int64_t per = int64_t{2} * obs_dim_ * sizeof(float) + sizeof(int32_t) + sizeof(float) + 2;
  return capacity_ * per + (tree_ ? tree_->memory_bytes() : 0);
}

bool ReplayBuffer::Add(std::span<const float> obs, int32_t action, float reward,
                       std::span<const float> next_obs, bool terminal, int nsteps) {
  if (static_cast<int>(obs.size()) != obs_dim_ || static_cast<int>(next_obs.size()) != obs_dim_) {
    throw std::invalid_argument("replay: expected observations of " + std::to_string(obs_dim_) +
                                " values, got " + std::to_string(obs.size()) + " and " +
                                std::to_string(next_obs.size()));
  }
  if (!std::isfinite(reward) || !AllFinite(obs) || !AllFinite(next_obs) || action < 0) {
    ++rejected_;
    return false;
  }
  const int64_t slot = next_;
  std::memcpy(obs_.get() + slot * obs_dim_, obs.data(), obs_dim_ * sizeof(float));
  std::memcpy(next_obs_.get() + slot * obs_dim_, next_obs.data(), obs_dim_ * sizeof(float));
  actions_[slot] = action;
  rewards_[slot] = reward;
  terminal_[slot] = terminal ? 1 : 0;
  nsteps_[slot] = static_cast<uint8_t>(nsteps);
  if (tree_) tree_->Set(slot, max_priority_);  // new transitions are replayed at least once soon
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++added_;
  return true;
}

int64_t ReplayBuffer::Add(const TransitionBatch& b) {
  const size_t n = b.count, d = b.obs_dim;
  if (static_cast<int>(d) != obs_dim_ || b.obs.size() != n * d || b.next_obs.size() != n * d ||
      b.actions.size() != n || b.rewards.size() != n || b.terminal.size() != n ||
      (!b.truncated.empty() && b.truncated.size() != n)) {
    throw std::invalid_argument(
        "replay: malformed TransitionBatch from worker " + std::to_string(b.worker_id) +
        " (count " + std::to_string(n) + ", obs_dim " + std::to_string(d) + " vs replay " +
        std::to_string(obs_dim_) + ", obs " + std::to_string(b.obs.size()) + ", next_obs " +
        std::to_string(b.next_obs.size()) + ", actions " + std::to_string(b.actions.size()) + ")");
  }
  int64_t stored = 0;
  for (size_t i = 0; i < n; ++i) {
    // Truncated transitions are stored as non-terminal: the target bootstraps from next_obs.
    stored += Add({b.obs.data() + i * d, d}, b.actions[i], b.rewards[i],
                  {b.next_obs.data() + i * d, d}, b.terminal[i] != 0)
                  ? 1
                  : 0;
  }
  return stored;
}

void ReplayBuffer::Sample(int batch_size, double beta, std::mt19937_64& rng, Batch* out) const {
  if (size_ == 0) throw std::logic_error("replay: Sample called on an empty buffer");
  out->Resize(obs_dim_, batch_size);
  const int B = batch_size;
  if (tree_) {
    // Stratified: one draw from each of B equal slices of the total priority mass.
    const double total = tree_->Total();
    const double slice = total / B;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double p_min = tree_->Min() / total;
    const double max_weight = std::pow(double(size_) * p_min, -beta);
    for (int j = 0; j < B; ++j) {
      const double mass = std::min((j + u(rng)) * slice, std::nextafter(total, 0.0));
      const int64_t slot = std::min(tree_->Find(mass), size_ - 1);
      out->indices[j] = slot;
      const double p = tree_->Get(slot) / total;
      out->weights[j] = static_cast<float>(std::pow(double(size_) * p, -beta) / max_weight);
    }
  } else {
    std::uniform_int_distribution<int64_t> pick(0, size_ - 1);
    for (int j = 0; j < B; ++j) out->indices[j] = pick(rng);
    out->weights.setOnes();
  }
  for (int j = 0; j < B; ++j) {
    const int64_t slot = out->indices[j];
    std::memcpy(out->states.col(j).data(), obs_.get() + slot * obs_dim_, obs_dim_ * sizeof(float));
    std::memcpy(out->states.col(B + j).data(), next_obs_.get() + slot * obs_dim_,
                obs_dim_ * sizeof(float));
    out->actions[j] = actions_[slot];
    out->rewards[j] = rewards_[slot];
    out->terminal[j] = terminal_[slot];
    out->nsteps[j] = nsteps_[slot];
  }
}

void ReplayBuffer::UpdatePriorities(std::span<const int64_t> indices, std::span<const float> td_abs) {
  if (!tree_) return;
  if (indices.size() != td_abs.size()) {
    throw std::invalid_argument("UpdatePriorities: " + std::to_string(indices.size()) +
                                " indices, " + std::to_string(td_abs.size()) + " TD errors");
  }
  for (size_t j = 0; j < indices.size(); ++j) {
    if (indices[j] < 0 || indices[j] >= size_ || !std::isfinite(td_abs[j])) continue;
    const double p = std::pow(std::abs(double(td_abs[j])) + options_.eps, options_.alpha);
    tree_->Set(indices[j], p);
    max_priority_ = std::max(max_priority_, p);
  }
}

// ---- n-step returns ------------------------------------------------------------------------------

NStepAccumulator::NStepAccumulator(int streams, int n, double gamma, int obs_dim)
    : n_(n), obs_dim_(obs_dim), gamma_(gamma) {
  if (streams < 1 || n < 1) {
    throw std::invalid_argument("NStepAccumulator: streams and n must be >= 1, got " +
                                std::to_string(streams) + ", " + std::to_string(n));
  }
  obs_.assign(static_cast<size_t>(streams) * n * obs_dim, 0.0f);
  actions_.assign(static_cast<size_t>(streams) * n, 0);
  rewards_.assign(static_cast<size_t>(streams) * n, 0.0f);
  head_.assign(streams, 0);
  count_.assign(streams, 0);
}

void NStepAccumulator::Push(int stream, std::span<const float> obs, int32_t action, float reward,
                            std::span<const float> next_obs, bool terminal, bool truncated,
                            ReplayBuffer* replay) {
  const int slot = (head_[stream] + count_[stream]) % n_;
  const size_t base = static_cast<size_t>(stream) * n_;
  std::copy(obs.begin(), obs.end(), obs_.begin() + (base + slot) * obs_dim_);
  actions_[base + slot] = action;
  rewards_[base + slot] = reward;
  ++count_[stream];
  if (count_[stream] == n_) {
    Emit(stream, head_[stream], next_obs, terminal, replay);  // the full n-step transition
    head_[stream] = (head_[stream] + 1) % n_;
    --count_[stream];
  }
  if (terminal || truncated) {
    while (count_[stream] > 0) {  // flush with m < n steps
      Emit(stream, head_[stream], next_obs, terminal, replay);
      head_[stream] = (head_[stream] + 1) % n_;
      --count_[stream];
    }
    head_[stream] = 0;
  }
}

void NStepAccumulator::Emit(int stream, int first, std::span<const float> next_obs, bool terminal,
                            ReplayBuffer* replay) {
  // R = sum_{k < m} gamma^k r_{t+k} over the m pending steps from `first`.
  const size_t base = static_cast<size_t>(stream) * n_;
  const int m = count_[stream];
  double ret = 0.0, discount = 1.0;
  for (int k = 0; k < m; ++k) {
    ret += discount * rewards_[base + (first + k) % n_];
    discount *= gamma_;
  }
  replay->Add({obs_.data() + (base + first) * obs_dim_, static_cast<size_t>(obs_dim_)},
              actions_[base + first], static_cast<float>(ret), next_obs, terminal, m);
}

}  // namespace wingman::learner
