#include "learner/nn/actor_critic.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace wingman::learner::nn {
namespace {

void Resize(MatrixXf& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) m.resize(rows, cols);
}

int Positive(const std::string& what, int value) {
  if (value < 1) {
    throw std::invalid_argument("actor-critic: " + what + " must be >= 1, got " +
                                std::to_string(value));
  }
  return value;
}

}  // namespace

ActorCriticSpec ActorCriticSpec::From(const ActorCriticOptions& options, int obs_dim,
                                      int num_actions) {
  ActorCriticSpec spec;
  spec.obs_dim = Positive("obs_dim", obs_dim);
  spec.num_actions = Positive("num_actions", num_actions);
  if (options.hidden.empty()) {
    throw std::invalid_argument("network.hidden: at least one layer is needed, got []");
  }
  for (int h : options.hidden) spec.hidden.push_back(Positive("network.hidden size", h));
  spec.activation = ParseActivation(options.activation);
  if (options.trunk != "shared" && options.trunk != "separate") {
    throw std::invalid_argument("network.trunk: unknown value '" + options.trunk +
                                "' (allowed: shared, separate)");
  }
  spec.shared = options.trunk == "shared";
  if (options.memory == "lstm") {
    spec.lstm = Positive("network.lstm_size", options.lstm_size);
  } else if (options.memory != "none") {
    throw std::invalid_argument("network.memory: unknown value '" + options.memory +
                                "' (allowed: none, lstm)");
  }
  return spec;
}

std::string ActorCriticSpec::ToString() const {
  std::ostringstream os;
  os << "ac-v1 in=" << obs_dim << " hidden=";
  for (size_t i = 0; i < hidden.size(); ++i) os << (i ? "," : "") << hidden[i];
  os << " act=" << nn::ToString(activation) << " trunk=" << (shared ? "shared" : "separate")
     << " lstm=" << lstm << " actions=" << num_actions;
  return os.str();
}

ActorCriticSpec ActorCriticSpec::Parse(const std::string& text) {
  std::istringstream is(text);
  std::string kind, token;
  is >> kind;
  if (kind != "ac-v1") {
    throw std::invalid_argument("architecture '" + text + "': not an actor-critic (ac-v1)");
  }
  ActorCriticSpec spec;
  int seen = 0;
  while (is >> token) {
    const auto eq = token.find('=');
    const std::string key = token.substr(0, eq),
                      value = eq == std::string::npos ? "" : token.substr(eq + 1);
    try {
      if (key == "in") {
        spec.obs_dim = std::stoi(value);
      } else if (key == "hidden") {
        std::istringstream hs(value);
        std::string h;
        while (std::getline(hs, h, ',')) spec.hidden.push_back(std::stoi(h));
      } else if (key == "act") {
        spec.activation = ParseActivation(value);
      } else if (key == "trunk") {
        if (value != "shared" && value != "separate") throw std::invalid_argument(value);
        spec.shared = value == "shared";
      } else if (key == "lstm") {
        spec.lstm = std::stoi(value);
      } else if (key == "actions") {
        spec.num_actions = std::stoi(value);
      } else {
        throw std::invalid_argument(key);
      }
    } catch (const std::exception&) {
      throw std::invalid_argument("architecture '" + text + "': bad field '" + token + "'");
    }
    ++seen;
  }
  if (seen != 6 || spec.obs_dim < 1 || spec.num_actions < 1 || spec.hidden.empty() ||
      spec.lstm < 0) {
    throw std::invalid_argument("architecture '" + text + "': incomplete or invalid");
  }
  return spec;
}

int64_t ActorCriticSpec::ParameterCount() const {
  int64_t count = 0;
  for (int k = 0; k < towers(); ++k) {
    int in = obs_dim;
    for (int h : hidden) {
      count += Linear::ParameterCount(in, h);
      in = h;
    }
    if (lstm > 0) {
      count += Lstm::ParameterCount(in, lstm);
      in = lstm;
    }
    const int outputs = shared ? num_actions + 1 : (k == 0 ? num_actions : 1);
    count += Linear::ParameterCount(in, outputs);
  }
  return count;
}

ActorCritic::ActorCritic(ActorCriticSpec spec) : spec_(std::move(spec)) {
  params_.assign(spec_.ParameterCount(), 0.0f);
  grads_.assign(params_.size(), 0.0f);
  Bind();
}

ActorCritic::ActorCritic(const ActorCritic& other) : spec_(other.spec_), params_(other.params_) {
  grads_.assign(params_.size(), 0.0f);
  Bind();
}

void ActorCritic::Bind() {
  towers_.assign(spec_.towers(), Tower{});
  float* p = params_.data();
  float* g = grads_.data();
  auto linear = [&](int in, int out) {
    Linear l{in, out, p, p + int64_t{out} * in, g, g + int64_t{out} * in};
    p += Linear::ParameterCount(in, out);
    g += Linear::ParameterCount(in, out);
    return l;
  };
  for (int k = 0; k < spec_.towers(); ++k) {
    Tower& t = towers_[k];
    int in = spec_.obs_dim;
    for (int h : spec_.hidden) {
      t.mlp.push_back(linear(in, h));
      in = h;
    }
    t.act.resize(t.mlp.size());
    if (spec_.lstm > 0) {
      t.recurrent = true;
      t.lstm = Lstm(in, spec_.lstm);
      t.lstm.Bind(p, g);
      p += Lstm::ParameterCount(in, spec_.lstm);
      g += Lstm::ParameterCount(in, spec_.lstm);
      in = spec_.lstm;
    }
    t.head = linear(in, spec_.shared ? spec_.num_actions + 1 : (k == 0 ? spec_.num_actions : 1));
  }
}

void ActorCritic::Initialize(Init init, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::fill(params_.begin(), params_.end(), 0.0f);
  const bool orthogonal = init == Init::kOrthogonal;
  const float hidden_gain = orthogonal ? std::sqrt(2.0f) : 1.0f;
  for (size_t k = 0; k < towers_.size(); ++k) {
    Tower& t = towers_[k];
    for (Linear& l : t.mlp) InitWeights(init, hidden_gain, rng, l.W());
    if (t.recurrent) {
      InitWeights(init, 1.0f, rng, t.lstm.Wx());
      InitWeights(init, 1.0f, rng, t.lstm.Wh());
      t.lstm.SetForgetBias(1.0f);
    }
    InitWeights(init, 1.0f, rng, t.head.W());
    // Policy head gain 0.01 (Andrychowicz et al. 2021): the first policy is nearly uniform.
    const int policy_rows = k == 0 ? spec_.num_actions : 0;
    t.head.W().topRows(policy_rows) *= 0.01f;
  }
}

void ActorCritic::ForwardTower(Tower& t, const ConstMatRef& obs, int steps, const uint8_t* reset,
                               const ConstMatRef& h0, const ConstMatRef& c0) {
  const Eigen::Index n = obs.cols();
  for (size_t i = 0; i < t.mlp.size(); ++i) {
    Resize(t.act[i], t.mlp[i].out, n);
    if (i == 0) {
      t.mlp[i].Forward(obs, t.act[i]);  // [h_0, N]
    } else {
      t.mlp[i].Forward(t.act[i - 1], t.act[i]);
    }
    ActivationForward(spec_.activation, t.act[i], t.act[i]);
  }
  if (t.recurrent) {
    const Eigen::Index batch = n / steps;
    Resize(t.lstm_h, spec_.lstm, n);
    Resize(t.h_last, spec_.lstm, batch);
    Resize(t.c_last, spec_.lstm, batch);
    t.lstm.Forward(t.act.back(), steps, reset, h0, c0, t.lstm_h, t.h_last, t.c_last);
  }
  Resize(t.out, t.head.out, n);
  t.head.Forward(t.Features(), t.out);
}

void ActorCritic::Forward(const ConstMatRef& obs, int steps, const uint8_t* reset,
                          const ConstMatRef& state0) {
  const Eigen::Index n = obs.cols();
  if (obs.rows() != spec_.obs_dim || steps < 1 || n % steps != 0) {
    throw std::invalid_argument("actor-critic: observations [" + std::to_string(obs.rows()) + ", " +
                                std::to_string(n) + "] are not " + std::to_string(steps) +
                                " steps of obs_dim " + std::to_string(spec_.obs_dim));
  }
  const Eigen::Index batch = n / steps, H = spec_.lstm, S = spec_.state_dim();
  if (S > 0 && (state0.rows() != S || state0.cols() != batch)) {
    throw std::invalid_argument("actor-critic: initial state is [" + std::to_string(state0.rows()) +
                                ", " + std::to_string(state0.cols()) + "], expected [" +
                                std::to_string(S) + ", " + std::to_string(batch) + "]");
  }
  input_ = obs;
  Resize(state_, S, batch);
  for (size_t k = 0; k < towers_.size(); ++k) {
    if (S > 0) {
      ForwardTower(towers_[k], input_, steps, reset, state0.middleRows(2 * H * k, H),
                   state0.middleRows(2 * H * k + H, H));
      state_.middleRows(2 * H * k, H) = towers_[k].h_last;
      state_.middleRows(2 * H * k + H, H) = towers_[k].c_last;
    } else {
      ForwardTower(towers_[k], input_, steps, reset, state0, state0);
    }
  }
  const Eigen::Index A = spec_.num_actions;
  logits_ = towers_[0].out.topRows(A);
  values_ = spec_.shared ? towers_[0].out.row(A).transpose() : towers_[1].out.row(0).transpose();
}

void ActorCritic::BackwardTower(Tower& t, const ConstMatRef& dout) {
  const Eigen::Index n = dout.cols();
  const MatrixXf& features = t.Features();
  t.head.BackwardParams(features, dout);
  Resize(t.delta, features.rows(), n);
  t.head.BackwardInput(dout, t.delta);  // dL/dfeatures   [F, N]
  if (t.recurrent) {
    Resize(t.delta2, t.act.back().rows(), n);
    t.lstm.Backward(t.act.back(), t.delta, t.delta2);
    std::swap(t.delta, t.delta2);
  }
  for (size_t i = t.mlp.size(); i-- > 0;) {
    ActivationBackward(spec_.activation, t.act[i], t.delta, t.delta);
    t.mlp[i].BackwardParams(i == 0 ? input_ : t.act[i - 1], t.delta);
    if (i == 0) break;
    Resize(t.delta2, t.mlp[i].in, n);
    t.mlp[i].BackwardInput(t.delta, t.delta2);
    std::swap(t.delta, t.delta2);
  }
}

void ActorCritic::Backward(const ConstMatRef& dlogits, const ConstVecRef& dvalues) {
  const Eigen::Index n = logits_.cols(), A = spec_.num_actions;
  if (dlogits.rows() != A || dlogits.cols() != n || dvalues.size() != n) {
    throw std::invalid_argument(
        "actor-critic backward: gradients of shape [" + std::to_string(dlogits.rows()) + ", " +
        std::to_string(dlogits.cols()) + "] and [" + std::to_string(dvalues.size()) +
        "] for a forward of " + std::to_string(n) + " samples");
  }
  Tower& pi = towers_[0];
  Resize(pi.dout, pi.head.out, n);
  pi.dout.topRows(A) = dlogits;
  if (spec_.shared) {
    pi.dout.row(A) = dvalues.transpose();
  } else {
    Tower& v = towers_[1];
    Resize(v.dout, 1, n);
    v.dout.row(0) = dvalues.transpose();
    BackwardTower(v, v.dout);
  }
  BackwardTower(pi, pi.dout);
}

void ActorCritic::SetParameters(std::span<const float> flat) {
  if (flat.size() != params_.size()) {
    throw std::invalid_argument("actor-critic: " + std::to_string(flat.size()) +
                                " parameters given, the network " + spec_.ToString() + " has " +
                                std::to_string(params_.size()));
  }
  std::copy(flat.begin(), flat.end(), params_.begin());
}

int SampleCategorical(const Eigen::Ref<const VectorXf>& logits, float u, float* log_prob) {
  const float m = logits.maxCoeff();
  const float total = (logits.array() - m).exp().sum();
  const float log_total = std::log(total);
  float target = u * total, cdf = 0.0f;
  int a = static_cast<int>(logits.size()) - 1;
  for (int i = 0; i < logits.size(); ++i) {
    cdf += std::exp(logits[i] - m);
    if (target < cdf) {
      a = i;
      break;
    }
  }
  if (log_prob != nullptr) *log_prob = logits[a] - m - log_total;
  return a;
}

}  // namespace wingman::learner::nn
