#include "learner/nn/network.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace wingman::learner::nn {

const char* ToString(Head head) { return head == Head::kQ ? "q" : "dueling"; }

Head ParseHead(const std::string& name) {
  if (name == "q") return Head::kQ;
  if (name == "dueling") return Head::kDueling;
  throw std::invalid_argument("unknown head '" + name + "' (allowed: q, dueling)");
}

NetworkSpec NetworkSpec::From(const NetworkOptions& options, int obs_dim, int num_actions) {
  if (obs_dim < 1) throw std::invalid_argument("network: obs_dim must be >= 1, got " + std::to_string(obs_dim));
  if (num_actions < 1) {
    throw std::invalid_argument("network: num_actions must be >= 1, got " + std::to_string(num_actions));
  }
  NetworkSpec spec;
  spec.obs_dim = obs_dim;
  spec.num_actions = num_actions;
  if (options.preset == "wingman") {
    spec.hidden = {128, 128};
    spec.activation = Activation::kReLU;
  } else if (options.preset == "thesis") {
    spec.hidden = {84, 32};
    spec.activation = Activation::kReLU;
  } else if (options.preset == "custom") {
    spec.hidden = options.hidden;
    spec.activation = ParseActivation(options.activation);
  } else {
    throw std::invalid_argument("network.preset: unknown preset '" + options.preset +
                                "' (allowed: wingman, thesis, custom)");
  }
  for (int h : spec.hidden) {
    if (h < 1) throw std::invalid_argument("network.hidden: sizes must be >= 1, got " + std::to_string(h));
  }
  spec.head = ParseHead(options.head);
  return spec;
}

std::string NetworkSpec::ToString() const {
  std::ostringstream os;
  os << "mlp-v1 in=" << obs_dim << " hidden=";
  for (size_t i = 0; i < hidden.size(); ++i) os << (i ? "," : "") << hidden[i];
  os << " act=" << nn::ToString(activation) << " head=" << nn::ToString(head)
     << " actions=" << num_actions;
  return os.str();
}

NetworkSpec NetworkSpec::Parse(const std::string& text) {
  std::istringstream is(text);
  std::string kind, token;
  is >> kind;
  if (kind != "mlp-v1") throw std::invalid_argument("architecture '" + text + "': unknown kind '" + kind + "'");
  NetworkSpec spec;
  int seen = 0;
  while (is >> token) {
    const auto eq = token.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("architecture '" + text + "': bad token '" + token + "'");
    const std::string key = token.substr(0, eq), value = token.substr(eq + 1);
    try {
      if (key == "in") {
        spec.obs_dim = std::stoi(value);
      } else if (key == "hidden") {
        std::istringstream hs(value);
        std::string h;
        while (std::getline(hs, h, ',')) spec.hidden.push_back(std::stoi(h));
      } else if (key == "act") {
        spec.activation = ParseActivation(value);
      } else if (key == "head") {
        spec.head = ParseHead(value);
      } else if (key == "actions") {
        spec.num_actions = std::stoi(value);
      } else {
        throw std::invalid_argument("unknown key");
      }
    } catch (const std::exception& e) {
      throw std::invalid_argument("architecture '" + text + "': bad field '" + token + "'");
    }
    ++seen;
  }
  if (seen != 5 || spec.obs_dim < 1 || spec.num_actions < 1) {
    throw std::invalid_argument("architecture '" + text + "': incomplete");
  }
  return spec;
}

int64_t NetworkSpec::ParameterCount() const {
  int64_t count = 0;
  int in = obs_dim;
  for (int h : hidden) {
    count += Linear::ParameterCount(in, h);
    in = h;
  }
  return count + Linear::ParameterCount(in, num_actions + (head == Head::kDueling ? 1 : 0));
}

int64_t NetworkSpec::MultiplyAddsPerSample() const {
  int64_t count = 0;
  int in = obs_dim;
  for (int h : hidden) {
    count += int64_t{in} * h;
    in = h;
  }
  return count + int64_t{in} * (num_actions + (head == Head::kDueling ? 1 : 0));
}

QNetwork::QNetwork(NetworkSpec spec) : spec_(std::move(spec)) {
  const int64_t p = spec_.ParameterCount();
  params_.assign(p, 0.0f);
  grads_.assign(p, 0.0f);
  BindLayers();
}

QNetwork::QNetwork(const QNetwork& other) : spec_(other.spec_), params_(other.params_) {
  grads_.assign(params_.size(), 0.0f);
  BindLayers();
}

void QNetwork::BindLayers() {
  layers_.clear();
  float* p = params_.data();
  float* g = grads_.data();
  int in = spec_.obs_dim;
  auto add = [&](int out) {
    Linear l{in, out, p, p + int64_t{out} * in, g, g + int64_t{out} * in};
    const int64_t n = Linear::ParameterCount(in, out);
    p += n;
    g += n;
    layers_.push_back(l);
    in = out;
  };
  for (int h : spec_.hidden) add(h);
  add(spec_.num_actions + (spec_.head == Head::kDueling ? 1 : 0));
  act_.assign(layers_.size(), {});
  capacity_ = 0;
}

void QNetwork::Initialize(Init init, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (size_t i = 0; i < layers_.size(); ++i) {
    const bool hidden = i + 1 < layers_.size();
    const float gain = (init == Init::kOrthogonal && hidden && spec_.activation == Activation::kReLU)
                           ? std::sqrt(2.0f)
                           : 1.0f;
    InitWeights(init, gain, rng, layers_[i].W());
    layers_[i].B().setZero();
  }
}

void QNetwork::Reserve(Eigen::Index batch) {
  if (batch <= capacity_) return;
  capacity_ = batch;
  int widest = spec_.obs_dim;
  input_.assign(static_cast<size_t>(spec_.obs_dim) * batch, 0.0f);
  for (size_t i = 0; i < layers_.size(); ++i) {
    act_[i].assign(static_cast<size_t>(layers_[i].out) * batch, 0.0f);
    widest = std::max(widest, layers_[i].out);
  }
  q_.assign(static_cast<size_t>(spec_.num_actions) * batch, 0.0f);
  delta_a_.assign(static_cast<size_t>(widest) * batch, 0.0f);
  delta_b_.assign(static_cast<size_t>(widest) * batch, 0.0f);
}

Eigen::Map<MatrixXf> QNetwork::Act(size_t layer, Eigen::Index cols) {
  return {act_[layer].data(), layers_[layer].out, cols};
}

Eigen::Map<const MatrixXf> QNetwork::Forward(const ConstMatRef& obs) {
  if (obs.rows() != spec_.obs_dim) {
    throw std::invalid_argument("QNetwork::Forward: expected " + std::to_string(spec_.obs_dim) +
                                " observation rows, got " + std::to_string(obs.rows()));
  }
  const Eigen::Index batch = obs.cols();
  Reserve(batch);
  last_batch_ = batch;
  Eigen::Map<MatrixXf> x(input_.data(), spec_.obs_dim, batch);
  x = obs;  // [obs_dim, B] kept for dW of the first layer
  const size_t last = layers_.size() - 1;
  for (size_t i = 0; i <= last; ++i) {
    auto a = Act(i, batch);  // [out_i, B]
    if (i == 0) {
      layers_[i].Forward(x, a);
    } else {
      layers_[i].Forward(Act(i - 1, batch), a);
    }
    if (i < last) ActivationForward(spec_.activation, a, a);
  }
  if (spec_.head == Head::kQ) return {act_[last].data(), spec_.num_actions, batch};
  Eigen::Map<MatrixXf> q(q_.data(), spec_.num_actions, batch);
  DuelingForward(Act(last, batch), q);  // [A+1, B] -> [A, B]
  return {q_.data(), spec_.num_actions, batch};
}

void QNetwork::Backward(const ConstMatRef& dq) {
  const Eigen::Index batch = dq.cols();
  if (dq.rows() != spec_.num_actions || batch > last_batch_) {
    throw std::invalid_argument("QNetwork::Backward: dq is [" + std::to_string(dq.rows()) + ", " +
                                std::to_string(batch) + "], the last forward was [" +
                                std::to_string(spec_.num_actions) + ", " +
                                std::to_string(last_batch_) + "]");
  }
  // The first `batch` columns of a buffer are contiguous (column-major), so views of the last
  // forward's activations restricted to those samples are plain maps.
  const size_t last = layers_.size() - 1;
  float* dz_buf = delta_a_.data();
  float* dx_buf = delta_b_.data();
  Eigen::Map<MatrixXf> dz(dz_buf, layers_[last].out, batch);  // dL/du   [out_L, B']
  if (spec_.head == Head::kQ) {
    dz = dq;
  } else {
    DuelingBackward(dq, dz);  // [A, B'] -> [A+1, B']
  }
  for (size_t i = last + 1; i-- > 0;) {
    Eigen::Map<MatrixXf> dzi(dz_buf, layers_[i].out, batch);  // [out_i, B']
    if (i == 0) {
      layers_[i].BackwardParams(Eigen::Map<const MatrixXf>(input_.data(), spec_.obs_dim, batch), dzi);
      break;
    }
    const auto prev = Act(i - 1, batch);                          // a_{i-1}   [in_i, B']
    layers_[i].BackwardParams(prev, dzi);
    Eigen::Map<MatrixXf> dx(dx_buf, layers_[i].in, batch);        // dL/da_{i-1}  [in_i, B']
    layers_[i].BackwardInput(dzi, dx);
    ActivationBackward(spec_.activation, prev, dx, dx);           // dL/dz_{i-1}  [in_i, B']
    std::swap(dz_buf, dx_buf);
  }
}

void QNetwork::GreedyActions(const ConstMatRef& obs, std::span<int32_t> out) {
  const auto q = Forward(obs);  // [A, B]
  if (static_cast<Eigen::Index>(out.size()) != q.cols()) {
    throw std::invalid_argument("GreedyActions: output has " + std::to_string(out.size()) +
                                " slots for " + std::to_string(q.cols()) + " observations");
  }
  for (Eigen::Index j = 0; j < q.cols(); ++j) {
    Eigen::Index best;
    q.col(j).maxCoeff(&best);
    out[j] = static_cast<int32_t>(best);
  }
}

void QNetwork::SetParameters(std::span<const float> flat) {
  if (flat.size() != params_.size()) {
    throw std::invalid_argument("QNetwork::SetParameters: expected " + std::to_string(params_.size()) +
                                " values for '" + spec_.ToString() + "', got " +
                                std::to_string(flat.size()));
  }
  std::copy(flat.begin(), flat.end(), params_.begin());
}

void QNetwork::SoftUpdateFrom(const QNetwork& source, float tau) {
  if (source.params_.size() != params_.size()) {
    throw std::invalid_argument("SoftUpdateFrom: architectures differ ('" + source.spec_.ToString() +
                                "' vs '" + spec_.ToString() + "')");
  }
  const auto n = static_cast<Eigen::Index>(params_.size());
  Eigen::Map<Eigen::ArrayXf> target(params_.data(), n);
  Eigen::Map<const Eigen::ArrayXf> online(source.params_.data(), n);
  target = tau * online + (1.0f - tau) * target;
}

int64_t QNetwork::buffer_bytes() const {
  int64_t floats = static_cast<int64_t>(input_.size() + q_.size() + delta_a_.size() + delta_b_.size());
  for (const auto& a : act_) floats += static_cast<int64_t>(a.size());
  return floats * static_cast<int64_t>(sizeof(float));
}

}  // namespace wingman::learner::nn
