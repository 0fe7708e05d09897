#include "learner/nn/init.h"

#include <Eigen/QR>

#include <cmath>
#include <stdexcept>

namespace wingman::learner::nn {

const char* ToString(Init init) {
  switch (init) {
    case Init::kHe: return "he";
    case Init::kXavier: return "xavier";
    case Init::kOrthogonal: return "orthogonal";
  }
  return "?";
}

Init ParseInit(const std::string& name) {
  if (name == "he") return Init::kHe;
  if (name == "xavier") return Init::kXavier;
  if (name == "orthogonal") return Init::kOrthogonal;
  throw std::invalid_argument("unknown init '" + name + "' (allowed: he, xavier, orthogonal)");
}

void InitWeights(Init init, float gain, std::mt19937_64& rng, Eigen::Map<Eigen::MatrixXf> w) {
  const auto out = w.rows(), in = w.cols();
  switch (init) {
    case Init::kHe: {
      std::normal_distribution<float> normal(0.0f, gain * std::sqrt(2.0f / float(in)));
      for (Eigen::Index k = 0; k < w.size(); ++k) w.data()[k] = normal(rng);
      break;
    }
    case Init::kXavier: {
      const float a = gain * std::sqrt(6.0f / float(in + out));
      std::uniform_real_distribution<float> uniform(-a, a);
      for (Eigen::Index k = 0; k < w.size(); ++k) w.data()[k] = uniform(rng);
      break;
    }
    case Init::kOrthogonal: {
      // QR of a tall Gaussian matrix: Q has orthonormal columns; transpose when w is wide.
      const auto rows = std::max(out, in), cols = std::min(out, in);
      std::normal_distribution<double> normal(0.0, 1.0);
      Eigen::MatrixXd g(rows, cols);
      for (Eigen::Index k = 0; k < g.size(); ++k) g.data()[k] = normal(rng);
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
      Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
      // Sign correction (diag of R positive) makes the distribution uniform (Mezzadri 2007).
      const Eigen::MatrixXd r = qr.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
      for (Eigen::Index c = 0; c < cols; ++c) {
        if (r(c, c) < 0) q.col(c) *= -1.0;
      }
      if (out >= in) {
        w = (gain * q).cast<float>();
      } else {
        w = (gain * q.transpose()).cast<float>();
      }
      break;
    }
  }
}

}  // namespace wingman::learner::nn
