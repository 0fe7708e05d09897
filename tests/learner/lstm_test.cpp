// The LSTM layer: finite-difference checks of its truncated-BPTT gradients (parameters and
// inputs, across an episode reset), and the reset semantics.
#include "learner/nn/lstm.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "learner/nn/init.h"

namespace wingman::learner::nn {
namespace {

MatrixXf Random(int rows, int cols, std::mt19937_64& rng, float scale = 1.0f) {
  std::normal_distribution<float> n(0.0f, scale);
  MatrixXf m(rows, cols);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = n(rng);
  return m;
}

struct LstmFixture {
  static constexpr int kIn = 3, kH = 4, kT = 5, kB = 3;
  std::vector<float> params, grads;
  Lstm lstm{kIn, kH};
  MatrixXf x, h0, c0, cot;
  std::vector<uint8_t> reset = std::vector<uint8_t>(kT * kB, 0);
  explicit LstmFixture(uint64_t seed) {
    std::mt19937_64 rng(seed);
    params.resize(Lstm::ParameterCount(kIn, kH));
    grads.resize(params.size());
    std::normal_distribution<float> n(0.0f, 0.5f);
    for (float& p : params) p = n(rng);
    lstm.Bind(params.data(), grads.data());
    x = Random(kIn, kT * kB, rng);
    h0 = Random(kH, kB, rng, 0.5f);
    c0 = Random(kH, kB, rng, 0.5f);
    cot = Random(kH, kT * kB, rng);
    reset[2 * kB + 1] = 1;  // sequence 1 starts a new episode at step 2
  }
  // f = sum(cot .* h)
  double Objective() {
    MatrixXf h(kH, kT * kB), hl(kH, kB), cl(kH, kB);
    lstm.Forward(x, kT, reset.data(), h0, c0, h, hl, cl);
    return (h.cast<double>().array() * cot.cast<double>().array()).sum();
  }
};

double RelativeError(double analytic, double numeric, double scale) {
  return std::abs(analytic - numeric) / scale;
}

TEST(Lstm, ParameterAndInputGradientsMatchFiniteDifferences) {
  LstmFixture f(7);
  f.Objective();
  MatrixXf dx(LstmFixture::kIn, LstmFixture::kT * LstmFixture::kB);
  f.lstm.Backward(f.x, f.cot, dx);
  const std::vector<float> analytic = f.grads;
  const double h = 1e-3;
  double scale = 1e-3, worst = 0;
  std::vector<double> numeric(f.params.size());
  for (size_t k = 0; k < f.params.size(); ++k) {
    const float keep = f.params[k];
    f.params[k] = keep + static_cast<float>(h);
    const double fp = f.Objective();
    f.params[k] = keep - static_cast<float>(h);
    const double fm = f.Objective();
    f.params[k] = keep;
    numeric[k] = (fp - fm) / (2 * h);
    scale = std::max(scale, std::abs(numeric[k]));
  }
  for (size_t k = 0; k < f.params.size(); ++k) {
    worst = std::max(worst, RelativeError(analytic[k], numeric[k], scale));
  }
  EXPECT_LT(worst, 1e-2) << "parameters: gradient scale " << scale;
  worst = 0;
  scale = 1e-3;
  std::vector<double> num_x(f.x.size());
  for (Eigen::Index k = 0; k < f.x.size(); ++k) {
    const float keep = f.x.data()[k];
    f.x.data()[k] = keep + static_cast<float>(h);
    const double fp = f.Objective();
    f.x.data()[k] = keep - static_cast<float>(h);
    const double fm = f.Objective();
    f.x.data()[k] = keep;
    num_x[k] = (fp - fm) / (2 * h);
    scale = std::max(scale, std::abs(num_x[k]));
  }
  for (Eigen::Index k = 0; k < f.x.size(); ++k) {
    worst = std::max(worst, RelativeError(dx.data()[k], num_x[k], scale));
  }
  EXPECT_LT(worst, 1e-2) << "inputs: gradient scale " << scale;
}

TEST(Lstm, GradientReachesEarlierStepsButNotAcrossAReset) {
  LstmFixture f(11);
  // Only the last step's output matters: its gradient must reach step 0's input of sequence 0
  // (BPTT), and must not reach steps before the reset of sequence 1.
  f.cot.setZero();
  f.cot.rightCols(LstmFixture::kB).setOnes();
  f.Objective();
  MatrixXf dx(LstmFixture::kIn, LstmFixture::kT * LstmFixture::kB);
  f.lstm.Backward(f.x, f.cot, dx);
  EXPECT_GT(dx.col(0).norm(), 1e-6f);                   // step 0, sequence 0
  EXPECT_EQ(dx.col(1).norm(), 0.0f);                    // step 0, sequence 1 (before its reset)
  EXPECT_EQ(dx.col(LstmFixture::kB + 1).norm(), 0.0f);  // step 1, sequence 1
  EXPECT_GT(dx.col(2 * LstmFixture::kB + 1).norm(), 1e-6f);  // step 2, sequence 1 (after)
}

TEST(Lstm, ResetMakesTheOutputIndependentOfTheCarriedState) {
  LstmFixture f(3);
  MatrixXf h(4, 15), hl(4, 3), cl(4, 3);
  f.lstm.Forward(f.x, 5, f.reset.data(), f.h0, f.c0, h, hl, cl);
  const MatrixXf first = h;
  f.h0.setRandom();
  f.c0.setRandom();
  f.lstm.Forward(f.x, 5, f.reset.data(), f.h0, f.c0, h, hl, cl);
  for (int t = 2; t < 5; ++t) {  // sequence 1 from its reset on: identical
    EXPECT_TRUE(h.col(t * 3 + 1).isApprox(first.col(t * 3 + 1), 1e-6f)) << "step " << t;
  }
  EXPECT_FALSE(h.col(0).isApprox(first.col(0), 1e-3f));  // sequence 0 depends on its state
  EXPECT_TRUE(hl.isApprox(h.rightCols(3)));
}

TEST(Lstm, RejectsInputThatIsNotWholeSteps) {
  LstmFixture f(1);
  MatrixXf x(3, 7), h(4, 7), hl(4, 3), cl(4, 3);
  EXPECT_THROW(f.lstm.Forward(x, 5, nullptr, f.h0, f.c0, h, hl, cl), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::learner::nn
