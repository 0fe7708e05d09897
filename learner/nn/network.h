// The Q-network: an MLP trunk (Linear + activation per hidden layer) and a head, either one
// linear output per action (`q`) or the dueling head (`dueling`, eq. 4.3: a value stream and an
// advantage stream, aggregated as Q = V + A - mean_a A).
//
// The thesis preset (fig. 6.3): obs -> 84 -> ReLU -> 32 -> ReLU -> one output per action.
// The wingman preset (the default): obs -> 128 -> ReLU -> 128 -> ReLU -> head. Measured on the
// default scenario library (300 training scenarios, 200 held-out starts, Double DQN, 600k steps,
// seeds 1-3): held-out goal 0.975 / 0.990 / 1.000 against the thesis network's 0.985 / 0.975 /
// 0.855 with everything else equal (`tests/learner/uav_learning_test.cpp` trains it).
//
// Parameters live in one flat std::vector<float> (layer by layer: W column-major, then b), so
// broadcasting weights, soft target updates and optimiser steps are single passes over one array.
// Activations are kept in buffers that grow to the largest batch seen and are then reused:
// Forward/Backward do not allocate after the first call at a given batch size or smaller.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learner/nn/init.h"
#include "learner/nn/layers.h"

namespace wingman::learner::nn {

// Storage aligned to Eigen's largest packet (64 bytes with AVX-512): Eigen's reductions peel
// their loops by the data's alignment, so a fixed alignment makes every sum, and so the whole
// training run, bit-reproducible from the seed whatever addresses the heap hands out.
using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

enum class Head { kQ, kDueling };
const char* ToString(Head head);          // "q" | "dueling"
Head ParseHead(const std::string& name);  // throws std::invalid_argument

// The network as configured (section `network` of the config).
struct NetworkOptions {
  std::string preset = "wingman";          // wingman | thesis | custom
  std::vector<int> hidden = {84, 32};      // hidden layer sizes (custom)
  std::string activation = "relu";         // relu | tanh (custom)
  std::string head = "q";                  // q | dueling
  std::string init = "he";                 // he | xavier | orthogonal
  template <class V>
  void Visit(V& v) {
    v.Choice("preset", preset,
             "wingman: 128 then 128 ReLU units (learns better, measured); thesis: fig. 6.3 (84 "
             "then 32 ReLU units); custom: use hidden and activation",
             {"wingman", "thesis", "custom"});
    v.Field("hidden", hidden, "hidden layer sizes when preset = custom", 1, 4096);
    v.Choice("activation", activation, "hidden activation when preset = custom", {"relu", "tanh"});
    v.Choice("head", head, "q: one output per action; dueling: V + A - mean A (eq. 4.3)",
             {"q", "dueling"});
    v.Choice("init", init, "weight initialisation", {"he", "xavier", "orthogonal"});
  }
};

// A concrete architecture: everything needed to rebuild the network, and its checkpoint identity.
struct NetworkSpec {
  int obs_dim = 0;
  int num_actions = 0;
  std::vector<int> hidden;
  Activation activation = Activation::kReLU;
  Head head = Head::kQ;

  // From the config plus the environment's sizes; throws std::invalid_argument on bad values.
  static NetworkSpec From(const NetworkOptions& options, int obs_dim, int num_actions);
  // "mlp-v1 in=3 hidden=84,32 act=relu head=q actions=5"; Parse is its inverse (throws).
  std::string ToString() const;
  static NetworkSpec Parse(const std::string& text);
  int64_t ParameterCount() const;
  int64_t MultiplyAddsPerSample() const;
  bool operator==(const NetworkSpec&) const = default;
};

class QNetwork {
 public:
  explicit QNetwork(NetworkSpec spec);
  QNetwork(const QNetwork& other);             // copies parameters (not buffers)
  QNetwork& operator=(const QNetwork&) = delete;

  // Initialises weights (biases 0); gains: sqrt(2) for ReLU hidden layers with orthogonal init.
  void Initialize(Init init, uint64_t seed);

  // Q(s, .) for a batch of observations.   obs: [obs_dim, B] -> Q: [num_actions, B]
  // The returned view is valid until the next Forward.
  Eigen::Map<const MatrixXf> Forward(const ConstMatRef& obs);
  // Gradient of a loss with respect to the parameters, given dL/dQ for the FIRST dq.cols()
  // samples of the last Forward (so a fused forward of [s | s'] can backpropagate s only).
  // Overwrites gradients().   dq: [num_actions, B'], B' <= B of the last Forward.
  void Backward(const ConstMatRef& dq);
  // Greedy actions argmax_a Q(s_j, a), ties to the lowest index.   obs: [obs_dim, B] -> out: [B]
  void GreedyActions(const ConstMatRef& obs, std::span<int32_t> out);

  const NetworkSpec& spec() const { return spec_; }
  int64_t parameter_count() const { return static_cast<int64_t>(params_.size()); }
  std::span<float> parameters() { return params_; }
  std::span<const float> parameters() const { return params_; }
  std::span<float> gradients() { return grads_; }
  std::span<const float> gradients() const { return grads_; }
  // Copies all parameters in from a flat vector (throws on a size mismatch).
  void SetParameters(std::span<const float> flat);
  // theta' <- tau theta + (1 - tau) theta'  (soft target update; tau = 1 is a hard copy).
  void SoftUpdateFrom(const QNetwork& source, float tau);
  // Bytes of activation buffers currently held (grows with the largest batch).
  int64_t buffer_bytes() const;

 private:
  void BindLayers();
  void Reserve(Eigen::Index batch);
  Eigen::Map<MatrixXf> Act(size_t layer, Eigen::Index cols);  // output of layer i [out_i, cols]

  NetworkSpec spec_;
  AlignedFloats params_;  // [P]
  AlignedFloats grads_;   // [P]
  std::vector<Linear> layers_; // hidden layers, then the output layer
  Eigen::Index capacity_ = 0;  // columns the buffers can hold
  Eigen::Index last_batch_ = 0;
  AlignedFloats input_;                 // [obs_dim, cap] copy of the last Forward's obs
  std::vector<AlignedFloats> act_;      // per layer [out_i, cap]
  AlignedFloats q_;                     // [A, cap] dueling output (q head: act_.back())
  AlignedFloats delta_a_, delta_b_;     // backprop scratch [max width, cap]
};

}  // namespace wingman::learner::nn
