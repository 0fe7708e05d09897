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
      (!b.truncated.empty() && b.truncated.size() != n) || (!b.steps.empty() && b.steps.size() != n)) {
    throw std::invalid_argument(
        "replay: malformed TransitionBatch from worker " + std::to_string(b.worker_id) +
        " (count " + std::to_string(n) + ", obs_dim " + std::to_string(d) + " vs replay " +
        std::to_string(obs_dim_) + ", obs " + std::to_string(b.obs.size()) + ", next_obs " +
        std::to_string(b.next_obs.size()) + ", actions " + std::to_string(b.actions.size()) + ")");
  }
  int64_t stored = 0;
  for (size_t i = 0; i < n; ++i) {
    // Truncated transitions are stored as non-terminal: the target bootstraps from next_obs.
    // steps (the n-step transitions of workers with replay.n_step > 1): m of R and gamma^m.
    const int m = b.steps.empty() ? 1 : static_cast<int>(b.steps[i]);
    stored += Add({b.obs.data() + i * d, d}, b.actions[i], b.rewards[i],
                  {b.next_obs.data() + i * d, d}, b.terminal[i] != 0, m)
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

// ---- checkpoint bytes ----------------------------------------------------------------------------
//   u32 obs_dim, i64 capacity, u8 prioritized, i64 next, size, added, rejected, f64 max_priority,
//   then for the first `size` slots: obs [size, obs_dim] f32, next_obs [size, obs_dim] f32,
//   actions [size] i32, rewards [size] f32, terminal [size] u8, nsteps [size] u8 and, when
//   prioritized, priorities [size] f64. The slots 0..size-1 are exactly the filled ones.

namespace {

template <class T>
void PutRaw(std::string& out, const T* data, size_t n) {
  out.append(reinterpret_cast<const char*>(data), n * sizeof(T));
}

class BytesIn {
 public:
  explicit BytesIn(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  void Read(T* data, uint64_t n, const char* what) {
    if (n > (bytes_.size() - pos_) / sizeof(T)) {
      throw std::invalid_argument(std::string("replay state truncated: ") + what + " needs " +
                                  std::to_string(n * sizeof(T)) + " bytes at offset " +
                                  std::to_string(pos_) + ", " +
                                  std::to_string(bytes_.size() - pos_) + " left");
    }
    std::memcpy(data, bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  template <class T>
  T Get(const char* what) {
    T v;
    Read(&v, 1, what);
    return v;
  }
  size_t left() const { return bytes_.size() - pos_; }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
};

}  // namespace

std::string ReplayBuffer::Serialize() const {
  std::string out;
  const uint32_t d = static_cast<uint32_t>(obs_dim_);
  const uint8_t prio = tree_ ? 1 : 0;
  PutRaw(out, &d, 1);
  PutRaw(out, &capacity_, 1);
  PutRaw(out, &prio, 1);
  for (const int64_t* v : {&next_, &size_, &added_, &rejected_}) PutRaw(out, v, 1);
  PutRaw(out, &max_priority_, 1);
  const size_t n = static_cast<size_t>(size_);
  PutRaw(out, obs_.get(), n * obs_dim_);
  PutRaw(out, next_obs_.get(), n * obs_dim_);
  PutRaw(out, actions_.get(), n);
  PutRaw(out, rewards_.get(), n);
  PutRaw(out, terminal_.get(), n);
  PutRaw(out, nsteps_.get(), n);
  if (tree_) {
    for (size_t i = 0; i < n; ++i) {
      const double p = tree_->Get(static_cast<int64_t>(i));
      PutRaw(out, &p, 1);
    }
  }
  return out;
}

void ReplayBuffer::Restore(std::string_view bytes, int32_t num_actions) {
  BytesIn in(bytes);
  const auto d = in.Get<uint32_t>("obs_dim");
  const auto capacity = in.Get<int64_t>("capacity");
  const auto prio = in.Get<uint8_t>("prioritized");
  if (static_cast<int>(d) != obs_dim_ || capacity != capacity_ || (prio != 0) != prioritized()) {
    throw std::invalid_argument(
        "replay state of obs_dim " + std::to_string(d) + ", capacity " + std::to_string(capacity) +
        ", prioritized " + std::to_string(prio) + " does not fit this buffer (obs_dim " +
        std::to_string(obs_dim_) + ", capacity " + std::to_string(capacity_) + ", prioritized " +
        std::to_string(prioritized()) + ")");
  }
  int64_t next = in.Get<int64_t>("next"), size = in.Get<int64_t>("size");
  int64_t added = in.Get<int64_t>("added"), rejected = in.Get<int64_t>("rejected");
  const double max_priority = in.Get<double>("max_priority");
  if (size < 0 || size > capacity_ || next < 0 || next >= capacity_ || added < size ||
      rejected < 0 || (size < capacity_ && next != size) || !std::isfinite(max_priority) ||
      max_priority <= 0) {
    throw std::invalid_argument("replay state inconsistent: next " + std::to_string(next) +
                                ", size " + std::to_string(size) + ", added " +
                                std::to_string(added) + ", capacity " + std::to_string(capacity_));
  }
  const auto n = static_cast<uint64_t>(size);
  const uint64_t expected = n * (2 * d * sizeof(float) + sizeof(int32_t) + sizeof(float) + 2 +
                                 (prio ? sizeof(double) : 0));
  if (in.left() != expected) {
    throw std::invalid_argument("replay state of " + std::to_string(n) + " transitions holds " +
                                std::to_string(in.left()) + " bytes of data, expected " +
                                std::to_string(expected));
  }
  in.Read(obs_.get(), n * d, "obs");
  in.Read(next_obs_.get(), n * d, "next_obs");
  in.Read(actions_.get(), n, "actions");
  in.Read(rewards_.get(), n, "rewards");
  in.Read(terminal_.get(), n, "terminal");
  in.Read(nsteps_.get(), n, "nsteps");
  const size_t values = n * d;
  if (!AllFinite({obs_.get(), values}) || !AllFinite({next_obs_.get(), values}) ||
      !AllFinite({rewards_.get(), static_cast<size_t>(n)})) {
    size_ = next_ = 0;
    throw std::invalid_argument("replay state holds a non-finite observation or reward");
  }
  for (uint64_t i = 0; i < n; ++i) {
    if (actions_[i] < 0 || actions_[i] >= num_actions || terminal_[i] > 1 || nsteps_[i] < 1) {
      size_ = next_ = 0;
      throw std::invalid_argument("replay state: slot " + std::to_string(i) + " has action " +
                                  std::to_string(actions_[i]) + " (of " +
                                  std::to_string(num_actions) + "), terminal " +
                                  std::to_string(terminal_[i]) + ", nsteps " +
                                  std::to_string(nsteps_[i]));
    }
  }
  if (tree_) {
    tree_ = std::make_unique<SumTree>(capacity_);
    for (uint64_t i = 0; i < n; ++i) {
      const double p = in.Get<double>("priority");
      if (!std::isfinite(p) || p < 0) {
        size_ = next_ = 0;
        throw std::invalid_argument("replay state: priority " + std::to_string(p) + " of slot " +
                                    std::to_string(i) + " is not a finite value >= 0");
      }
      tree_->Set(static_cast<int64_t>(i), p);
    }
  }
  next_ = next, size_ = size, added_ = added, rejected_ = rejected;
  max_priority_ = max_priority;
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
  Push(stream, obs, action, reward, next_obs, terminal, truncated,
       [replay](std::span<const float> o, int32_t a, float ret, std::span<const float> next,
                bool term, int m) { replay->Add(o, a, ret, next, term, m); });
}

void NStepAccumulator::Push(int stream, std::span<const float> obs, int32_t action, float reward,
                            std::span<const float> next_obs, bool terminal, bool truncated,
                            const Sink& sink) {
  const int slot = (head_[stream] + count_[stream]) % n_;
  const size_t base = static_cast<size_t>(stream) * n_;
  std::copy(obs.begin(), obs.end(), obs_.begin() + (base + slot) * obs_dim_);
  actions_[base + slot] = action;
  rewards_[base + slot] = reward;
  ++count_[stream];
  if (count_[stream] == n_) {
    Emit(stream, head_[stream], next_obs, terminal, sink);  // the full n-step transition
    head_[stream] = (head_[stream] + 1) % n_;
    --count_[stream];
  }
  if (terminal || truncated) {
    while (count_[stream] > 0) {  // flush with m < n steps
      Emit(stream, head_[stream], next_obs, terminal, sink);
      head_[stream] = (head_[stream] + 1) % n_;
      --count_[stream];
    }
    head_[stream] = 0;
  }
}

void NStepAccumulator::Emit(int stream, int first, std::span<const float> next_obs, bool terminal,
                            const Sink& sink) {
  // R = sum_{k < m} gamma^k r_{t+k} over the m pending steps from `first`.
  const size_t base = static_cast<size_t>(stream) * n_;
  const int m = count_[stream];
  double ret = 0.0, discount = 1.0;
  for (int k = 0; k < m; ++k) {
    ret += discount * rewards_[base + (first + k) % n_];
    discount *= gamma_;
  }
  sink({obs_.data() + (base + first) * obs_dim_, static_cast<size_t>(obs_dim_)},
       actions_[base + first], static_cast<float>(ret), next_obs, terminal, m);
}

}  // namespace wingman::learner
