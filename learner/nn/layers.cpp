#include "learner/nn/layers.h"

#include <stdexcept>

namespace wingman::learner::nn {

const char* ToString(Activation a) {
  switch (a) {
    case Activation::kIdentity: return "identity";
    case Activation::kReLU: return "relu";
    case Activation::kTanh: return "tanh";
  }
  return "?";
}

Activation ParseActivation(const std::string& name) {
  if (name == "identity") return Activation::kIdentity;
  if (name == "relu") return Activation::kReLU;
  if (name == "tanh") return Activation::kTanh;
  throw std::invalid_argument("unknown activation '" + name + "' (allowed: identity, relu, tanh)");
}

void Linear::Forward(const ConstMatRef& x, MatRef z) const {
  z.noalias() = W() * x;  // [out, in] x [in, B] -> [out, B]
  z.colwise() += B();     // + b broadcast over the batch
}

void Linear::BackwardParams(const ConstMatRef& x, const ConstMatRef& dz) const {
  dW().noalias() = dz * x.transpose();  // [out, B] x [B, in] -> [out, in]
  dB().noalias() = dz.rowwise().sum();  // [out]
}

void Linear::BackwardInput(const ConstMatRef& dz, MatRef dx) const {
  dx.noalias() = W().transpose() * dz;  // [in, out] x [out, B] -> [in, B]
}

void ActivationForward(Activation a, const ConstMatRef& z, MatRef y) {
  switch (a) {
    case Activation::kIdentity: y = z; break;
    case Activation::kReLU: y = z.cwiseMax(0.0f); break;
    case Activation::kTanh: y = z.array().tanh().matrix(); break;
  }
}

void ActivationBackward(Activation a, const ConstMatRef& y, const ConstMatRef& dy, MatRef dz) {
  switch (a) {
    case Activation::kIdentity: dz = dy; break;
    case Activation::kReLU: dz = (y.array() > 0.0f).select(dy, 0.0f); break;
    case Activation::kTanh: dz = (dy.array() * (1.0f - y.array().square())).matrix(); break;
  }
}

void SoftmaxForward(const ConstMatRef& z, MatRef y) {
  for (Eigen::Index j = 0; j < z.cols(); ++j) {
    const float m = z.col(j).maxCoeff();
    y.col(j) = (z.col(j).array() - m).exp().matrix();  // [n]
    y.col(j) /= y.col(j).sum();
  }
}

void SoftmaxBackward(const ConstMatRef& y, const ConstMatRef& dy, MatRef dz) {
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    const float dot = dy.col(j).dot(y.col(j));
    dz.col(j) = (y.col(j).array() * (dy.col(j).array() - dot)).matrix();  // [n]
  }
}

void LogSoftmaxForward(const ConstMatRef& z, MatRef y) {
  for (Eigen::Index j = 0; j < z.cols(); ++j) {
    const float m = z.col(j).maxCoeff();
    const float log_sum = std::log((z.col(j).array() - m).exp().sum());
    y.col(j) = (z.col(j).array() - m - log_sum).matrix();  // [n]
  }
}

void LogSoftmaxBackward(const ConstMatRef& y, const ConstMatRef& dy, MatRef dz) {
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    const float total = dy.col(j).sum();
    dz.col(j) = (dy.col(j).array() - y.col(j).array().exp() * total).matrix();  // [n]
  }
}

void DuelingForward(const ConstMatRef& u, MatRef q) {
  const Eigen::Index n = q.rows();
  for (Eigen::Index j = 0; j < u.cols(); ++j) {
    const auto advantage = u.col(j).tail(n);                 // A(s_j, .)   [n]
    const float shift = u(0, j) - advantage.mean();          // V(s_j) - mean_b A(s_j, b)
    q.col(j) = (advantage.array() + shift).matrix();         // Q(s_j, .)   [n]
  }
}

void DuelingBackward(const ConstMatRef& dq, MatRef du) {
  const Eigen::Index n = dq.rows();
  for (Eigen::Index j = 0; j < dq.cols(); ++j) {
    const float total = dq.col(j).sum();
    du(0, j) = total;                                                     // dV        [1]
    du.col(j).tail(n) = (dq.col(j).array() - total / float(n)).matrix();  // dA        [n]
  }
}

}  // namespace wingman::learner::nn
