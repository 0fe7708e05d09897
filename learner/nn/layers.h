// Building blocks of the Eigen networks: a linear layer and the activations (ReLU, tanh, softmax,
// log-softmax), each as a forward function and its vector-Jacobian product (backward).
//
// Conventions (all of learner/nn):
//   - float32, column-major; activations are [features, batch]: one column per sample, so a
//     sample's features are contiguous and an [E, obs_dim] row-major observation block of the
//     environment is exactly an [obs_dim, E] column-major matrix (no copy, no transpose).
//   - Backward functions overwrite their outputs (no accumulation): one backward per forward.
//   - Nothing here allocates: callers pass preallocated outputs (Eigen::Ref of the right shape).
#pragma once

#include <Eigen/Core>

#include <string>

namespace wingman::learner::nn {

using MatrixXf = Eigen::MatrixXf;
using VectorXf = Eigen::VectorXf;
using MatRef = Eigen::Ref<MatrixXf>;
using ConstMatRef = Eigen::Ref<const MatrixXf>;
using VecRef = Eigen::Ref<VectorXf>;
using ConstVecRef = Eigen::Ref<const VectorXf>;

enum class Activation { kIdentity, kReLU, kTanh };
const char* ToString(Activation a);  // "identity" | "relu" | "tanh"
// Parses a name; throws std::invalid_argument naming the value and the allowed names.
Activation ParseActivation(const std::string& name);

// A linear layer y = W x + b over non-owning views into a network's flat parameter and gradient
// vectors. W is [out, in] column-major, b is [out].
struct Linear {
  int in = 0;
  int out = 0;
  float* w = nullptr;   // [out, in]
  float* b = nullptr;   // [out]
  float* dw = nullptr;  // [out, in]
  float* db = nullptr;  // [out]

  Eigen::Map<MatrixXf> W() const { return {w, out, in}; }
  Eigen::Map<VectorXf> B() const { return {b, out}; }
  Eigen::Map<MatrixXf> dW() const { return {dw, out, in}; }
  Eigen::Map<VectorXf> dB() const { return {db, out}; }
  static int64_t ParameterCount(int in, int out) { return int64_t{out} * in + out; }

  // z = W x + b.    x: [in, B] -> z: [out, B]
  void Forward(const ConstMatRef& x, MatRef z) const;
  // dW = dz x^T, db = sum_j dz_j (overwritten).   x: [in, B], dz: [out, B]
  void BackwardParams(const ConstMatRef& x, const ConstMatRef& dz) const;
  // dx = W^T dz.   dz: [out, B] -> dx: [in, B]
  void BackwardInput(const ConstMatRef& dz, MatRef dx) const;
};

// y = f(z), elementwise; z and y may be the same matrix (in place).   [n, B] -> [n, B]
void ActivationForward(Activation a, const ConstMatRef& z, MatRef y);
// dz = dy * f'(z), written from the forward output y (ReLU: y > 0; tanh: 1 - y^2), so a layer
// keeps only its post-activation values. dy and dz may alias.   [n, B]
void ActivationBackward(Activation a, const ConstMatRef& y, const ConstMatRef& dy, MatRef dz);

// Column-wise softmax y_i = exp(z_i - max z) / sum_k exp(z_k - max z).   [n, B] -> [n, B]
void SoftmaxForward(const ConstMatRef& z, MatRef y);
// dz = y * (dy - sum_i dy_i y_i), per column.   y, dy: [n, B] -> dz: [n, B]
void SoftmaxBackward(const ConstMatRef& y, const ConstMatRef& dy, MatRef dz);
// Column-wise log-softmax y_i = z_i - max z - log sum_k exp(z_k - max z).   [n, B] -> [n, B]
void LogSoftmaxForward(const ConstMatRef& z, MatRef y);
// dz = dy - softmax(z) * sum_i dy_i, with softmax(z) = exp(y).   y, dy: [n, B] -> dz: [n, B]
void LogSoftmaxBackward(const ConstMatRef& y, const ConstMatRef& dy, MatRef dz);

// Dueling aggregation (eq. 4.3 with Wang et al.'s mean-advantage baseline):
//   u = [V; A_1..A_n] -> Q_a = V + A_a - (1/n) sum_b A_b.      u: [n+1, B] -> q: [n, B]
void DuelingForward(const ConstMatRef& u, MatRef q);
//   dV = sum_a dQ_a,  dA_a = dQ_a - (1/n) sum_b dQ_b.           dq: [n, B] -> du: [n+1, B]
void DuelingBackward(const ConstMatRef& dq, MatRef du);

}  // namespace wingman::learner::nn
