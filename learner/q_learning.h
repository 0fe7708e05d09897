// What the DQN family shares (thesis section 4.2): the options of table 4.1, the online and target
// networks, the TD step (loss on Q(s_j, a_j) - y_j, backpropagation, gradient clipping, optimiser)
// and the target-network update. Each algorithm computes its own target y_j in its own file:
//   dqn.h         y = c r + gamma^n (1 - d) max_a Q'(s', a)                      (algorithm 4.1)
//   double_dqn.h  y = c r + gamma^n (1 - d) Q'(s', argmax_a Q(s', a))            (eq. 4.2)
// with c = reward_scale (1 in the thesis), so Q estimates c times the return.
// Dueling DQN is Double DQN with the dueling head (network.head = dueling, eq. 4.3).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "learner/nn/network.h"
#include "learner/nn/loss.h"
#include "learner/nn/optimizer.h"
#include "learner/replay.h"

namespace wingman::learner {

struct DqnOptions {
  double gamma = 0.95;            // table 4.1: discount factor
  // r is multiplied by this in the TD target (Q is scaled alike). 0.01 keeps Q near 1 with the
  // +150/-100 rewards, so Huber's unit threshold does not clip nearly every gradient (measured on
  // the small set: held-out goal 0.33 with 1, 0.87 with 0.01). The thesis preset sets 1.
  double reward_scale = 0.01;
  int batch_size = 32;            // table 4.1: mini-batch size
  // Adam / RMSProp step size. 3e-4: with 1e-3 the held-out success swings between evaluations
  // (0.61-0.98 on one seed) and ends lower on 2 of 3 seeds (docs/performance.md).
  double learning_rate = 3e-4;
  std::string optimizer = "adam"; // adam | rmsprop
  std::string loss = "huber";     // huber | mse (eq. 4.1 is the squared error)
  double huber_delta = 1.0;       // Huber threshold kappa
  double max_grad_norm = 10.0;    // clip the gradient's L2 norm (0: off)
  std::string target_update = "soft";  // soft: theta' <- tau theta + (1-tau) theta' every K; hard: copy every K
  double tau = 0.001;             // table 4.1: target smooth factor
  int target_update_every = 1;    // table 4.1: target update frequency K (updates)
  template <class V>
  void Visit(V& v) {
    v.Field("gamma", gamma, "discount factor (table 4.1: 0.95)", 0.0, 1.0);
    v.Field("reward_scale", reward_scale,
            "rewards are multiplied by this in the TD target (the thesis' +150/-100 make Q ~ 100)",
            1e-6, 1e6);
    v.Field("batch_size", batch_size, "mini-batch size (table 4.1: 32)", 1, 65536);
    v.Field("learning_rate", learning_rate, "optimiser step size", 1e-8, 1.0);
    v.Choice("optimizer", optimizer, "optimiser", {"adam", "rmsprop"});
    v.Choice("loss", loss, "TD loss: huber, or mse (eq. 4.1)", {"huber", "mse"});
    v.Field("huber_delta", huber_delta, "Huber threshold", 1e-6, 1e6);
    v.Field("max_grad_norm", max_grad_norm, "gradient L2-norm clip (0: off)", 0.0, 1e9);
    v.Choice("target_update", target_update,
             "soft: theta' <- tau theta + (1 - tau) theta' every K updates; hard: copy every K",
             {"soft", "hard"});
    v.Field("tau", tau, "target smooth factor (table 4.1: 0.001)", 0.0, 1.0);
    v.Field("target_update_every", target_update_every,
            "target update frequency K in updates (table 4.1: 1)", 1, 100000000);
  }
};

// Metrics of one update; averaged over a window by MetricsWindow.
struct UpdateMetrics {
  bool accepted = false;  // false: the batch or its loss was not finite and was skipped
  float loss = 0;         // weighted mean TD loss
  float q_taken = 0;      // mean Q(s_j, a_j)
  float target = 0;       // mean y_j
  float td_abs = 0;       // mean |Q(s_j, a_j) - y_j|
  float grad_norm = 0;    // L2 norm of the gradient before clipping
};

class QLearner {
 public:
  QLearner(const DqnOptions& options, const nn::NetworkSpec& spec, nn::Init init, uint64_t seed);
  virtual ~QLearner() = default;
  QLearner(const QLearner&) = delete;
  QLearner& operator=(const QLearner&) = delete;

  // One gradient step on a mini-batch. A batch with a non-finite value, or a non-finite loss or
  // gradient, is rejected (counted in rejected_batches()) and leaves the weights unchanged.
  virtual UpdateMetrics Update(const Batch& batch) = 0;
  virtual const char* name() const = 0;

  // |delta_j| of the last accepted update, for prioritised replay.   [B]
  std::span<const float> td_abs() const { return {td_abs_.data(), td_abs_.size()}; }
  nn::QNetwork& online() { return online_; }
  const nn::QNetwork& online() const { return online_; }
  const nn::QNetwork& target() const { return target_; }
  // Sets theta' directly (tests, and resuming from a checkpoint).
  void SetTargetParameters(std::span<const float> flat) { target_.SetParameters(flat); }
  // y_j of the last update.   [B]
  const Eigen::VectorXf& td_target() const { return td_target_; }
  const DqnOptions& options() const { return options_; }
  uint64_t updates() const { return updates_; }
  uint64_t rejected_batches() const { return rejected_; }
  // Resuming from a training checkpoint (learner/learner_state.h).
  const nn::Optimizer& optimizer() const { return optimizer_; }
  nn::Optimizer& mutable_optimizer() { return optimizer_; }
  void SetCounters(uint64_t updates, uint64_t rejected) { updates_ = updates, rejected_ = rejected; }

 protected:
  // The shared second half of Update: given Q(s_j, .) of the online network (from its last
  // Forward, first B columns) and the targets y_j, takes the gradient step and updates the target
  // network.   q: [A, B], td_target: [B]
  UpdateMetrics TdStep(const Batch& batch, const Eigen::Ref<const Eigen::MatrixXf>& q,
                       const Eigen::VectorXf& td_target);
  bool BatchIsFinite(const Batch& batch) const;
  UpdateMetrics Reject();
  // gamma^n for the batch's n-step counts.
  float Discount(int n) const { return n < static_cast<int>(gamma_pow_.size()) ? gamma_pow_[n] : 0.0f; }

  DqnOptions options_;
  nn::QNetwork online_;   // Q(s, a; theta)
  nn::QNetwork target_;   // Q'(s, a; theta')
  nn::Optimizer optimizer_;
  nn::Loss loss_;
  Eigen::VectorXf td_target_;   // [B] y_j
  Eigen::VectorXf q_taken_;     // [B] Q(s_j, a_j)
  Eigen::VectorXf dloss_;       // [B] dL/dQ(s_j, a_j)
  Eigen::MatrixXf dq_;          // [A, B] dL/dQ(s_j, .)
  std::vector<float> td_abs_;   // [B]
  std::vector<float> gamma_pow_;
  float reward_scale_ = 1.0f;
  uint64_t updates_ = 0, rejected_ = 0;
};

// Builds the algorithm named by `algo` (dqn | ddqn | dueling); for dueling the head is forced to
// the dueling head. Throws std::invalid_argument for an unknown name.
std::unique_ptr<QLearner> MakeQLearner(const std::string& algo, const DqnOptions& options,
                                       nn::NetworkSpec spec, nn::Init init, uint64_t seed);

// Running means of UpdateMetrics over a window of updates.
class MetricsWindow {
 public:
  void Add(const UpdateMetrics& m);
  int64_t count() const { return count_; }
  int64_t rejected() const { return rejected_; }
  UpdateMetrics Mean() const;
  void Clear() { *this = MetricsWindow(); }

 private:
  int64_t count_ = 0, rejected_ = 0;
  double loss_ = 0, q_ = 0, target_ = 0, td_ = 0, grad_ = 0;
};

}  // namespace wingman::learner
