// The actor-critic network of A3C and PPO: a policy pi(a|s) (a categorical distribution over the
// 5 pitch actions, from logits) and a value V(s), on the layers of learner/nn.
//
//   shared trunk:    obs -> MLP -> [LSTM] -> Linear(A + 1) -> (logits [A], V [1])
//   separate nets:   obs -> MLP -> [LSTM] -> Linear(A) -> logits   (policy tower)
//                    obs -> MLP -> [LSTM] -> Linear(1) -> V        (value tower)
//
// The recurrent state of the network is [h; c] of each tower's LSTM: state_dim = towers * 2 * H
// (0 without memory). Forward runs T steps of B sequences at once (column t * B + j, the layout of
// a RolloutSegment), resetting the state where an episode began; the feed-forward network is the
// special case T = 1, in any column order.
//
// Parameters in one flat vector, tower by tower (policy first): MLP layers (W col-major, b),
// LSTM (Wx, Wh, b), head (W, b). Continuous (Gaussian) actions are not implemented: the
// environment has no continuous action mode.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "learner/nn/init.h"
#include "learner/nn/layers.h"
#include "learner/nn/lstm.h"
#include "learner/nn/network.h"

namespace wingman::learner::nn {

// The network as configured (section `a3c.network` / `ppo.network`).
struct ActorCriticOptions {
  std::vector<int> hidden = {64, 64};  // MLP layer sizes before the (optional) LSTM
  std::string activation = "tanh";     // relu | tanh
  std::string trunk = "shared";        // shared | separate
  std::string memory = "none";         // none | lstm
  int lstm_size = 64;                  // LSTM units H (memory = lstm)
  std::string init = "orthogonal";     // he | xavier | orthogonal
  template <class V>
  void Visit(V& v) {
    v.Field("hidden", hidden, "MLP layer sizes (before the LSTM when memory = lstm)", 1, 4096);
    v.Choice("activation", activation, "hidden activation", {"relu", "tanh"});
    v.Choice("trunk", trunk, "shared: one trunk with a policy and a value head; separate: two nets",
             {"shared", "separate"});
    v.Choice("memory", memory, "none: feed-forward; lstm: an LSTM core after the MLP (BPTT)",
             {"none", "lstm"});
    v.Field("lstm_size", lstm_size, "LSTM units (memory = lstm)", 1, 4096);
    v.Choice("init", init, "weight initialisation", {"he", "xavier", "orthogonal"});
  }
};

struct ActorCriticSpec {
  int obs_dim = 0;
  int num_actions = 0;
  std::vector<int> hidden;
  Activation activation = Activation::kTanh;
  bool shared = true;
  int lstm = 0;  // LSTM units, 0: feed-forward

  // Throws std::invalid_argument on bad values.
  static ActorCriticSpec From(const ActorCriticOptions& options, int obs_dim, int num_actions);
  // "ac-v1 in=3 hidden=64,64 act=tanh trunk=shared lstm=0 actions=5"; Parse is its inverse.
  std::string ToString() const;
  static ActorCriticSpec Parse(const std::string& text);
  int towers() const { return shared ? 1 : 2; }
  int state_dim() const { return towers() * 2 * lstm; }
  int64_t ParameterCount() const;
  bool operator==(const ActorCriticSpec&) const = default;
};

class ActorCritic {
 public:
  explicit ActorCritic(ActorCriticSpec spec);
  ActorCritic(const ActorCritic& other);  // copies parameters (not buffers)
  ActorCritic& operator=(const ActorCritic&) = delete;

  // Orthogonal/He/Xavier weights, biases 0, hidden gain sqrt(2) (ReLU) or 5/3 (tanh) for
  // orthogonal init, policy head gain 0.01 (near-uniform first policy), value head gain 1, LSTM
  // forget bias 1.
  void Initialize(Init init, uint64_t seed);

  // T steps of B sequences.  obs: [obs_dim, T*B]; reset: [T*B] or nullptr; state0: [S, B]
  // (ignored when S = 0). Results stay valid until the next Forward.
  void Forward(const ConstMatRef& obs, int steps, const uint8_t* reset, const ConstMatRef& state0);
  const MatrixXf& logits() const { return logits_; }      // [A, T*B]
  const VectorXf& values() const { return values_; }      // [T*B]
  const MatrixXf& final_state() const { return state_; }  // [S, B] after the last step
  // Overwrites gradients() from dL/dlogits [A, T*B] and dL/dV [T*B] of the last Forward.
  void Backward(const ConstMatRef& dlogits, const ConstVecRef& dvalues);

  const ActorCriticSpec& spec() const { return spec_; }
  int state_dim() const { return spec_.state_dim(); }
  int64_t parameter_count() const { return static_cast<int64_t>(params_.size()); }
  std::span<float> parameters() { return params_; }
  std::span<const float> parameters() const { return params_; }
  std::span<float> gradients() { return grads_; }
  std::span<const float> gradients() const { return grads_; }
  void SetParameters(std::span<const float> flat);  // throws on a size mismatch

 private:
  struct Tower {
    std::vector<Linear> mlp;
    Lstm lstm;
    bool recurrent = false;
    Linear head;
    // Buffers of the last Forward.
    std::vector<MatrixXf> act;  // per MLP layer [h_i, N]
    MatrixXf lstm_h;            // [H, N]
    MatrixXf out;               // [head.out, N]
    MatrixXf h_last, c_last;    // [H, B]
    MatrixXf delta, delta2;     // backprop scratch
    MatrixXf dout;              // [head.out, N]
    const MatrixXf& Features() const { return recurrent ? lstm_h : act.back(); }
  };
  void Bind();
  void ForwardTower(Tower& tower, const ConstMatRef& obs, int steps, const uint8_t* reset,
                    const ConstMatRef& h0, const ConstMatRef& c0);
  void BackwardTower(Tower& tower, const ConstMatRef& dout);

  ActorCriticSpec spec_;
  AlignedFloats params_, grads_;  // [P], 64-byte aligned: reproducible reductions (network.h)
  std::vector<Tower> towers_;     // policy (or shared) tower, then the value tower
  MatrixXf input_;                // [obs_dim, N] copy of the last Forward's observations
  MatrixXf logits_;               // [A, N]
  VectorXf values_;               // [N]
  MatrixXf state_;                // [S, B]
  MatrixXf scratch_in_;           // [obs_dim, N] dL/dobs (discarded)
};

// Categorical sampling from logits with inverse-CDF on a uniform u in [0, 1).
int SampleCategorical(const Eigen::Ref<const VectorXf>& logits, float u, float* log_prob);

}  // namespace wingman::learner::nn
