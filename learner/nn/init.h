// Weight initialisation. Biases start at zero.
//   he:         W ~ N(0, 2 / fan_in)                       (He et al. 2015, for ReLU)
//   xavier:     W ~ U(-a, a), a = sqrt(6 / (fan_in + fan_out))   (Glorot & Bengio 2010, for tanh)
//   orthogonal: W = gain * (orthogonal rows or columns of a Gaussian matrix's QR)  (Saxe et al. 2014)
#pragma once

#include <Eigen/Core>

#include <random>
#include <string>

namespace wingman::learner::nn {

enum class Init { kHe, kXavier, kOrthogonal };
const char* ToString(Init init);          // "he" | "xavier" | "orthogonal"
Init ParseInit(const std::string& name);  // throws std::invalid_argument

// Fills w ([out, in]) in place.
void InitWeights(Init init, float gain, std::mt19937_64& rng, Eigen::Map<Eigen::MatrixXf> w);

}  // namespace wingman::learner::nn
