#include "learner/nn/lstm.h"

#include <stdexcept>
#include <string>

namespace wingman::learner::nn {
namespace {

void Resize(MatrixXf& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) m.resize(rows, cols);
}

template <class Block>
void SigmoidInPlace(Block&& z) {
  z = (1.0f + (-z.array()).exp()).inverse().matrix();
}

}  // namespace

void Lstm::Bind(float* params, float* grads) {
  const int64_t gx = int64_t{4} * hidden_ * in_, gh = int64_t{4} * hidden_ * hidden_;
  wx_ = params;
  wh_ = params + gx;
  b_ = params + gx + gh;
  dwx_ = grads;
  dwh_ = grads + gx;
  db_ = grads + gx + gh;
}

void Lstm::SetForgetBias(float forget_bias) {
  B().segment(hidden_, hidden_).setConstant(forget_bias);
}

void Lstm::Forward(const ConstMatRef& x, int steps, const uint8_t* reset, const ConstMatRef& h0,
                   const ConstMatRef& c0, MatRef h, MatRef h_last, MatRef c_last) {
  const Eigen::Index n = x.cols(), H = hidden_;
  if (steps < 1 || n % steps != 0 || x.rows() != in_) {
    throw std::invalid_argument("lstm: input [" + std::to_string(x.rows()) + ", " +
                                std::to_string(n) + "] does not hold " + std::to_string(steps) +
                                " steps of " + std::to_string(in_) + " features");
  }
  const Eigen::Index batch = n / steps;
  steps_ = steps;
  if (reset != nullptr) {
    reset_.assign(reset, reset + n);
  } else {
    reset_.clear();
  }
  Resize(gates_, 4 * H, n);
  Resize(h_prev_, H, n);
  Resize(c_prev_, H, n);
  Resize(c_, H, n);
  Resize(tanh_c_, H, n);
  gates_.noalias() = Wx() * x;  // [4H, in] x [in, T*B]: the input part of every step at once
  gates_.colwise() += B();
  for (int t = 0; t < steps; ++t) {
    const Eigen::Index at = t * batch;
    auto hp = h_prev_.middleCols(at, batch);  // [H, B]
    auto cp = c_prev_.middleCols(at, batch);
    if (t == 0) {
      hp = h0;
      cp = c0;
    } else {
      hp = h.middleCols(at - batch, batch);
      cp = c_.middleCols(at - batch, batch);
    }
    if (reset != nullptr) {
      for (Eigen::Index j = 0; j < batch; ++j) {
        if (reset[at + j]) {
          hp.col(j).setZero();
          cp.col(j).setZero();
        }
      }
    }
    auto z = gates_.middleCols(at, batch);  // [4H, B]
    z.noalias() += Wh() * hp;
    SigmoidInPlace(z.topRows(2 * H));                                         // i, f
    z.middleRows(2 * H, H) = z.middleRows(2 * H, H).array().tanh().matrix();  // g
    SigmoidInPlace(z.bottomRows(H));                                          // o
    auto c = c_.middleCols(at, batch);
    auto tc = tanh_c_.middleCols(at, batch);
    c = (z.middleRows(H, H).array() * cp.array() +
         z.topRows(H).array() * z.middleRows(2 * H, H).array())
            .matrix();  // c_t = f * c_{t-1} + i * g
    tc = c.array().tanh().matrix();
    h.middleCols(at, batch) = (z.bottomRows(H).array() * tc.array()).matrix();  // o * tanh(c_t)
  }
  h_last = h.rightCols(batch);
  c_last = c_.rightCols(batch);
}

void Lstm::Backward(const ConstMatRef& x, const ConstMatRef& dh, MatRef dx) {
  const Eigen::Index n = gates_.cols(), H = hidden_, batch = n / steps_;
  Resize(dgates_, 4 * H, n);
  MatrixXf dh_next = MatrixXf::Zero(H, batch), dc_next = MatrixXf::Zero(H, batch);
  for (int t = steps_ - 1; t >= 0; --t) {
    const Eigen::Index at = t * batch;
    const auto gate = gates_.middleCols(at, batch);
    const auto i = gate.topRows(H).array(), f = gate.middleRows(H, H).array();
    const auto g = gate.middleRows(2 * H, H).array(), o = gate.bottomRows(H).array();
    const auto tc = tanh_c_.middleCols(at, batch).array();
    const Eigen::ArrayXXf dht = dh.middleCols(at, batch).array() + dh_next.array();  // [H, B]
    const Eigen::ArrayXXf dc = dht * o * (1.0f - tc.square()) + dc_next.array();
    auto dz = dgates_.middleCols(at, batch);  // dL/dz_t, pre-activation   [4H, B]
    dz.topRows(H) = (dc * g * i * (1.0f - i)).matrix();
    dz.middleRows(H, H) = (dc * c_prev_.middleCols(at, batch).array() * f * (1.0f - f)).matrix();
    dz.middleRows(2 * H, H) = (dc * i * (1.0f - g.square())).matrix();
    dz.bottomRows(H) = (dht * tc * o * (1.0f - o)).matrix();
    if (t == 0) break;  // truncation: no gradient into the segment's initial state
    dh_next.noalias() = Wh().transpose() * dz;  // [H, 4H] x [4H, B]
    dc_next = (dc * f).matrix();
    if (!reset_.empty()) {
      for (Eigen::Index j = 0; j < batch; ++j) {
        if (reset_[at + j]) {  // the state entering step t was zeroed: nothing flows further back
          dh_next.col(j).setZero();
          dc_next.col(j).setZero();
        }
      }
    }
  }
  Eigen::Map<MatrixXf>(dwx_, 4 * H, in_).noalias() = dgates_ * x.transpose();
  Eigen::Map<MatrixXf>(dwh_, 4 * H, H).noalias() = dgates_ * h_prev_.transpose();
  Eigen::Map<VectorXf>(db_, 4 * H).noalias() = dgates_.rowwise().sum();
  dx.noalias() = Wx().transpose() * dgates_;  // [in, 4H] x [4H, T*B]
}

}  // namespace wingman::learner::nn
