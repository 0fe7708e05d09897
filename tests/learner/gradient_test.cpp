// Finite-difference checks of every layer, loss and the dueling head, and of the whole network's
// parameter gradient: analytic vector-Jacobian products against central differences in double
// precision on the float code (step 1e-3, tolerance relative to the gradient scale).
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "learner/nn/layers.h"
#include "learner/nn/loss.h"
#include "learner/nn/network.h"

namespace wingman::learner::nn {
namespace {

MatrixXf RandomMatrix(int rows, int cols, std::mt19937_64& rng, float scale = 1.0f) {
  std::normal_distribution<float> n(0.0f, scale);
  MatrixXf m(rows, cols);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = n(rng);
  return m;
}

// Scalar objective f(x) = sum(c .* g(x)) with a fixed random cotangent c; its gradient with
// respect to x is the vector-Jacobian product VJP(c).
void CheckVjp(const MatrixXf& x, const MatrixXf& cotangent,
              const std::function<MatrixXf(const MatrixXf&)>& forward,
              const std::function<MatrixXf(const MatrixXf&, const MatrixXf&)>& vjp,
              double tolerance = 2e-2) {
  const MatrixXf analytic = vjp(x, cotangent);
  ASSERT_EQ(analytic.rows(), x.rows());
  ASSERT_EQ(analytic.cols(), x.cols());
  const double h = 1e-3;
  double max_err = 0, scale = 1e-3;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    MatrixXf xp = x, xm = x;
    xp.data()[k] += static_cast<float>(h);
    xm.data()[k] -= static_cast<float>(h);
    const double fp = (forward(xp).cast<double>().array() * cotangent.cast<double>().array()).sum();
    const double fm = (forward(xm).cast<double>().array() * cotangent.cast<double>().array()).sum();
    const double numeric = (fp - fm) / (2 * h);
    max_err = std::max(max_err, std::abs(numeric - analytic.data()[k]));
    scale = std::max(scale, std::abs(numeric));
  }
  EXPECT_LT(max_err / scale, tolerance) << "max abs error " << max_err << ", scale " << scale;
}

TEST(Gradient, Tanh) {
  std::mt19937_64 rng(1);
  const MatrixXf x = RandomMatrix(6, 4, rng), c = RandomMatrix(6, 4, rng);
  auto fwd = [](const MatrixXf& z) { MatrixXf y(z.rows(), z.cols()); ActivationForward(Activation::kTanh, z, y); return y; };
  CheckVjp(x, c, fwd, [&](const MatrixXf& z, const MatrixXf& dy) {
    MatrixXf dz(z.rows(), z.cols());
    ActivationBackward(Activation::kTanh, fwd(z), dy, dz);
    return dz;
  });
}

TEST(Gradient, ReLU) {
  std::mt19937_64 rng(2);
  MatrixXf x = RandomMatrix(6, 4, rng);
  for (Eigen::Index k = 0; k < x.size(); ++k) {  // keep away from the kink at 0
    if (std::abs(x.data()[k]) < 0.05f) x.data()[k] = 0.3f;
  }
  const MatrixXf c = RandomMatrix(6, 4, rng);
  auto fwd = [](const MatrixXf& z) { MatrixXf y(z.rows(), z.cols()); ActivationForward(Activation::kReLU, z, y); return y; };
  CheckVjp(x, c, fwd, [&](const MatrixXf& z, const MatrixXf& dy) {
    MatrixXf dz(z.rows(), z.cols());
    ActivationBackward(Activation::kReLU, fwd(z), dy, dz);
    return dz;
  });
}

TEST(Gradient, Softmax) {
  std::mt19937_64 rng(3);
  const MatrixXf x = RandomMatrix(5, 3, rng), c = RandomMatrix(5, 3, rng);
  auto fwd = [](const MatrixXf& z) { MatrixXf y(z.rows(), z.cols()); SoftmaxForward(z, y); return y; };
  CheckVjp(x, c, fwd, [&](const MatrixXf& z, const MatrixXf& dy) {
    MatrixXf dz(z.rows(), z.cols());
    SoftmaxBackward(fwd(z), dy, dz);
    return dz;
  });
  const MatrixXf y = fwd(x);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(y.col(j).sum(), 1.0f, 1e-6f);
}

TEST(Gradient, LogSoftmax) {
  std::mt19937_64 rng(4);
  const MatrixXf x = RandomMatrix(5, 3, rng, 3.0f), c = RandomMatrix(5, 3, rng);
  auto fwd = [](const MatrixXf& z) { MatrixXf y(z.rows(), z.cols()); LogSoftmaxForward(z, y); return y; };
  CheckVjp(x, c, fwd, [&](const MatrixXf& z, const MatrixXf& dy) {
    MatrixXf dz(z.rows(), z.cols());
    LogSoftmaxBackward(fwd(z), dy, dz);
    return dz;
  });
  // Numerically stable for large logits.
  MatrixXf big(2, 1), out(2, 1);
  big << 1000.0f, 0.0f;
  LogSoftmaxForward(big, out);
  EXPECT_NEAR(out(0, 0), 0.0f, 1e-6f);
  EXPECT_NEAR(out(1, 0), -1000.0f, 1e-3f);
}

TEST(Gradient, DuelingHead) {
  std::mt19937_64 rng(5);
  const MatrixXf u = RandomMatrix(6, 4, rng), c = RandomMatrix(5, 4, rng);  // [V; A_1..5]
  auto fwd = [](const MatrixXf& x) { MatrixXf q(x.rows() - 1, x.cols()); DuelingForward(x, q); return q; };
  CheckVjp(u, c, fwd, [](const MatrixXf& x, const MatrixXf& dq) {
    MatrixXf du(x.rows(), x.cols());
    DuelingBackward(dq, du);
    return du;
  });
  // eq. 4.3 with the mean baseline: mean_a Q(s, a) = V(s).
  const MatrixXf q = fwd(u);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(q.col(j).mean(), u(0, j), 1e-5f);
}

TEST(Gradient, LinearInputAndParameters) {
  std::mt19937_64 rng(6);
  const int in = 4, out = 3, batch = 5;
  std::vector<float> p(Linear::ParameterCount(in, out)), g(p.size());
  Linear lin{in, out, p.data(), p.data() + out * in, g.data(), g.data() + out * in};
  lin.W() = RandomMatrix(out, in, rng);
  lin.B() = RandomMatrix(out, 1, rng);
  const MatrixXf x = RandomMatrix(in, batch, rng), c = RandomMatrix(out, batch, rng);
  auto fwd_x = [&](const MatrixXf& xx) { MatrixXf z(out, batch); lin.Forward(xx, z); return z; };
  CheckVjp(x, c, fwd_x, [&](const MatrixXf&, const MatrixXf& dz) {
    MatrixXf dx(in, batch);
    lin.BackwardInput(dz, dx);
    return dx;
  });
  // Parameters: treat the flat [W; b] as the input.
  const MatrixXf theta = Eigen::Map<MatrixXf>(p.data(), static_cast<int>(p.size()), 1);
  auto fwd_p = [&](const MatrixXf& t) {
    std::copy(t.data(), t.data() + t.size(), p.begin());
    return fwd_x(x);
  };
  CheckVjp(theta, c, fwd_p, [&](const MatrixXf& t, const MatrixXf& dz) {
    std::copy(t.data(), t.data() + t.size(), p.begin());
    lin.BackwardParams(x, dz);
    return MatrixXf(Eigen::Map<MatrixXf>(g.data(), static_cast<int>(g.size()), 1));
  });
}

void CheckLoss(Loss kind) {
  std::mt19937_64 rng(7);
  const int B = 8;
  VectorXf pred = RandomMatrix(B, 1, rng, 2.0f), target = RandomMatrix(B, 1, rng, 2.0f);
  VectorXf w = RandomMatrix(B, 1, rng).cwiseAbs();
  for (int j = 0; j < B; ++j) {  // keep |d| away from the Huber kink at 1
    if (std::abs(std::abs(pred[j] - target[j]) - 1.0f) < 0.05f) pred[j] += 0.2f;
  }
  auto loss = [&](const VectorXf& p, VectorXf* grad) {
    VectorXf g(B);
    const float l = kind == Loss::kMse ? MseLoss(p, target, w, g) : HuberLoss(p, target, w, 1.0f, g);
    if (grad) *grad = g;
    return l;
  };
  VectorXf analytic;
  loss(pred, &analytic);
  for (int j = 0; j < B; ++j) {
    VectorXf pp = pred, pm = pred;
    pp[j] += 1e-3f;
    pm[j] -= 1e-3f;
    const double numeric = (double(loss(pp, nullptr)) - double(loss(pm, nullptr))) / 2e-3;
    EXPECT_NEAR(numeric, analytic[j], 1e-3 + 1e-2 * std::abs(numeric)) << "sample " << j;
  }
}

TEST(Gradient, MseLoss) { CheckLoss(Loss::kMse); }
TEST(Gradient, HuberLoss) { CheckLoss(Loss::kHuber); }

TEST(Loss, HuberValues) {
  VectorXf p(2), t(2), w(2), g(2);
  p << 0.5f, 3.0f;
  t << 0.0f, 0.0f;
  w << 1.0f, 1.0f;
  // (0.5^2 / 2 + 1 * (3 - 0.5)) / 2 = (0.125 + 2.5) / 2
  EXPECT_FLOAT_EQ(HuberLoss(p, t, w, 1.0f, g), 1.3125f);
  EXPECT_FLOAT_EQ(g[0], 0.25f);
  EXPECT_FLOAT_EQ(g[1], 0.5f);
}

// The whole network, both heads and both activations: dL/dtheta against finite differences.
void CheckNetwork(Head head, Activation act) {
  NetworkSpec spec{3, 4, {7, 5}, act, head};
  QNetwork net(spec);
  net.Initialize(Init::kXavier, 11);
  std::mt19937_64 rng(8);
  const MatrixXf obs = RandomMatrix(3, 6, rng), c = RandomMatrix(4, 6, rng);
  std::vector<float> theta(net.parameters().begin(), net.parameters().end());
  auto objective = [&](const std::vector<float>& t) {
    net.SetParameters(t);
    return double((net.Forward(obs).array() * c.array()).sum());
  };
  objective(theta);
  net.Backward(c);
  const std::vector<float> analytic(net.gradients().begin(), net.gradients().end());
  double max_err = 0, scale = 1e-3;
  for (size_t k = 0; k < theta.size(); ++k) {
    auto tp = theta, tm = theta;
    tp[k] += 1e-3f;
    tm[k] -= 1e-3f;
    const double numeric = (objective(tp) - objective(tm)) / 2e-3;
    max_err = std::max(max_err, std::abs(numeric - analytic[k]));
    scale = std::max(scale, std::abs(numeric));
  }
  EXPECT_LT(max_err / scale, 2e-2) << spec.ToString() << ": max error " << max_err;
}

TEST(Gradient, NetworkQHeadTanh) { CheckNetwork(Head::kQ, Activation::kTanh); }
TEST(Gradient, NetworkDuelingHeadTanh) { CheckNetwork(Head::kDueling, Activation::kTanh); }
TEST(Gradient, NetworkQHeadReLU) { CheckNetwork(Head::kQ, Activation::kReLU); }

TEST(Network, BackwardOnFirstColumnsOfAFusedForward) {
  // Forward of [s | s'] then Backward for s only equals Forward(s), Backward(s).
  NetworkSpec spec{3, 5, {84, 32}, Activation::kReLU, Head::kQ};
  QNetwork a(spec);
  a.Initialize(Init::kHe, 3);
  QNetwork b(a);
  std::mt19937_64 rng(9);
  const MatrixXf s = RandomMatrix(3, 8, rng), s2 = RandomMatrix(3, 8, rng), dq = RandomMatrix(5, 8, rng);
  MatrixXf both(3, 16);
  both << s, s2;
  a.Forward(both);
  a.Backward(dq);
  b.Forward(s);
  b.Backward(dq);
  for (size_t k = 0; k < a.gradients().size(); ++k) {
    ASSERT_NEAR(a.gradients()[k], b.gradients()[k], 1e-5f) << k;
  }
}

TEST(Network, ThesisPresetShapes) {
  NetworkOptions o;
  o.preset = "thesis";
  const NetworkSpec spec = NetworkSpec::From(o, 3, 5);
  EXPECT_EQ(spec.hidden, (std::vector<int>{84, 32}));
  EXPECT_EQ(spec.ParameterCount(), 3 * 84 + 84 + 84 * 32 + 32 + 32 * 5 + 5);
  EXPECT_EQ(spec.MultiplyAddsPerSample(), 3 * 84 + 84 * 32 + 32 * 5);  // 3,100
  EXPECT_EQ(NetworkSpec::Parse(spec.ToString()), spec);
  o.preset = "custom";
  o.hidden = {0};
  EXPECT_THROW(NetworkSpec::From(o, 3, 5), std::invalid_argument);
}

TEST(Network, ForwardRejectsWrongObservationSize) {
  QNetwork net(NetworkSpec{3, 5, {8}, Activation::kReLU, Head::kQ});
  EXPECT_THROW(net.Forward(MatrixXf::Zero(4, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::learner::nn
