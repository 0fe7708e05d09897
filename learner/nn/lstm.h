// LSTM layer (Hochreiter & Schmidhuber 1997, with the forget gate of Gers et al. 2000) run over a
// segment of T steps of B sequences, and its truncated back-propagation through time.
//
// Gate order i, f, g, o (PyTorch's), per step t:
//   z_t = Wx x_t + Wh h_{t-1} + b                              [4H, B]
//   i = sigmoid(z_i),  f = sigmoid(z_f),  g = tanh(z_g),  o = sigmoid(z_o)
//   c_t = f * c_{t-1} + i * g,    h_t = o * tanh(c_t)          [H, B]
//
// Sequences: column t * B + j of a [*, T * B] matrix is step t of sequence j (exactly the
// [T, E, obs_dim] row-major layout of common/messages.h RolloutSegment). A reset flag on column
// t * B + j zeroes (h_{t-1}, c_{t-1}) of sequence j before step t: an episode began there.
//
// Truncated BPTT: gradients flow back through the T steps of the segment and stop at its initial
// state (the state the actor carried in, sent with the segment) and at every reset.
//
// Parameters are views into a network's flat vectors (as nn::Linear): Wx [4H, in], Wh [4H, H],
// b [4H], each column-major, in that order.
#pragma once

#include <cstdint>
#include <vector>

#include "learner/nn/layers.h"

namespace wingman::learner::nn {

class Lstm {
 public:
  Lstm() = default;
  Lstm(int in, int hidden) : in_(in), hidden_(hidden) {}
  static int64_t ParameterCount(int in, int hidden) {
    return int64_t{4} * hidden * in + int64_t{4} * hidden * hidden + int64_t{4} * hidden;
  }
  int in() const { return in_; }
  int hidden() const { return hidden_; }

  // Binds the parameter and gradient views (ParameterCount floats each, Wx, Wh, b).
  void Bind(float* params, float* grads);
  // Sets the forget-gate bias to `forget_bias` (1 is the usual start, Jozefowicz et al. 2015).
  void SetForgetBias(float forget_bias);

  // Runs T steps. x: [in, T*B]; reset: [T*B] flags or nullptr; h0, c0: [H, B].
  // Writes h: [H, T*B] and the final state (h_T, c_T) to h_last, c_last ([H, B]).
  // Keeps what Backward needs until the next Forward.
  void Forward(const ConstMatRef& x, int steps, const uint8_t* reset, const ConstMatRef& h0,
               const ConstMatRef& c0, MatRef h, MatRef h_last, MatRef c_last);
  // Given dL/dh for every step (dh: [H, T*B]) of the last Forward with input x, overwrites the
  // parameter gradients and writes dL/dx ([in, T*B]).
  void Backward(const ConstMatRef& x, const ConstMatRef& dh, MatRef dx);

  Eigen::Map<MatrixXf> Wx() const { return {wx_, 4 * hidden_, in_}; }      // [4H, in]
  Eigen::Map<MatrixXf> Wh() const { return {wh_, 4 * hidden_, hidden_}; }  // [4H, H]
  Eigen::Map<VectorXf> B() const { return {b_, 4 * hidden_}; }             // [4H]

 private:
  int in_ = 0, hidden_ = 0;
  int steps_ = 0;
  float *wx_ = nullptr, *wh_ = nullptr, *b_ = nullptr;
  float *dwx_ = nullptr, *dwh_ = nullptr, *db_ = nullptr;
  // Kept from Forward, each [*, T*B]: gates after their nonlinearity (i, f, g, o), the state
  // entering each step (after resets), the cell state and tanh of it.
  MatrixXf gates_, h_prev_, c_prev_, c_, tanh_c_;
  MatrixXf dgates_;             // [4H, T*B] scratch of Backward
  std::vector<uint8_t> reset_;  // [T*B] copy of the reset flags (empty: none)
};

}  // namespace wingman::learner::nn
