// wingman._core.Policy: a checkpoint (.wnet) acting through Wingman's own forward pass.
//   Q network ("mlp-v1 ..."): q_values(obs) -> [B, A]; act(obs) -> argmax_a Q (ties: lowest a)
//   actor-critic ("ac-v1 ...", feed-forward): logits(obs) -> [B, A], value(obs) -> [B];
//   act(obs) -> argmax_a pi (the Python side samples from the logits when asked)
// obs: float32 [B, obs_dim] (or [obs_dim]), as the environment writes it; no further scaling.
#include <memory>
#include <nlohmann/json.hpp>

#include "learner/nn/checkpoint.h"
#include "python/bindings.h"

namespace wingman::python {
namespace {

using learner::nn::ActorCritic;
using learner::nn::ActorCriticSpec;
using learner::nn::NetworkSpec;
using learner::nn::QNetwork;

class PyPolicy {
 public:
  explicit PyPolicy(const std::string& path) : path_(path) {
    const learner::nn::Checkpoint ckpt = learner::nn::ReadCheckpoint(path);
    architecture_ = ckpt.architecture;
    metadata_ = ckpt.metadata;
    if (ckpt.architecture.rfind("mlp-", 0) == 0) {
      q_ = std::make_unique<QNetwork>(NetworkSpec::Parse(ckpt.architecture));
      q_->SetParameters(ckpt.params);
      obs_dim_ = q_->spec().obs_dim;
      num_actions_ = q_->spec().num_actions;
    } else if (ckpt.architecture.rfind("ac-", 0) == 0) {
      const ActorCriticSpec spec = ActorCriticSpec::Parse(ckpt.architecture);
      if (spec.lstm > 0) {
        throw std::invalid_argument(path + ": recurrent actor-critic ('" + ckpt.architecture +
                                    "'): Policy acts with feed-forward networks only");
      }
      ac_ = std::make_unique<ActorCritic>(spec);
      ac_->SetParameters(ckpt.params);
      obs_dim_ = spec.obs_dim;
      num_actions_ = spec.num_actions;
    } else {
      throw std::invalid_argument(path + ": unknown network architecture '" + ckpt.architecture +
                                  "'");
    }
  }

  std::string kind() const { return q_ ? "q" : "actor_critic"; }

  // [B, A] outputs of the network: Q values or policy logits.
  py::array_t<float> Outputs(const py::array& obs_in) {
    auto obs = ObsBatch(obs_in, obs_dim_);
    const Eigen::Index b = obs.ndim() == 1 ? 1 : obs.shape(0);
    Eigen::Map<const learner::nn::MatrixXf> x(obs.data(), obs_dim_, b);  // [obs_dim, B]
    py::array_t<float> out({static_cast<py::ssize_t>(b), static_cast<py::ssize_t>(num_actions_)});
    Eigen::Map<learner::nn::MatrixXf> y(out.mutable_data(), num_actions_, b);  // [A, B]
    if (q_) {
      y = q_->Forward(x);
    } else {
      ac_->Forward(x, 1, nullptr, learner::nn::MatrixXf(0, b));
      y = ac_->logits();
    }
    return out;
  }

  py::array_t<float> Values(const py::array& obs_in) {
    if (!ac_) throw std::invalid_argument(path_ + ": a Q network has no value head (use q_values)");
    auto obs = ObsBatch(obs_in, obs_dim_);
    const Eigen::Index b = obs.ndim() == 1 ? 1 : obs.shape(0);
    Eigen::Map<const learner::nn::MatrixXf> x(obs.data(), obs_dim_, b);
    ac_->Forward(x, 1, nullptr, learner::nn::MatrixXf(0, b));
    py::array_t<float> out(static_cast<py::ssize_t>(b));
    std::copy(ac_->values().data(), ac_->values().data() + b, out.mutable_data());
    return out;
  }

  // Greedy actions [B] (ties to the lowest index, as QNetwork::GreedyActions).
  py::array_t<int64_t> Greedy(const py::array& obs) {
    py::array_t<float> y = Outputs(obs);
    const py::ssize_t b = y.shape(0);
    py::array_t<int64_t> a(b);
    auto r = y.unchecked<2>();
    auto w = a.mutable_unchecked<1>();
    for (py::ssize_t j = 0; j < b; ++j) {
      int best = 0;
      for (int k = 1; k < num_actions_; ++k) {
        if (r(j, k) > r(j, best)) best = k;
      }
      w(j) = best;
    }
    return a;
  }

  // The flat parameter vector (docs/checkpoint-format.md order).
  py::array_t<float> Parameters() const {
    std::span<const float> p = q_ ? q_->parameters() : ac_->parameters();
    py::array_t<float> out(static_cast<py::ssize_t>(p.size()));
    std::copy(p.begin(), p.end(), out.mutable_data());
    return out;
  }

  const std::string& path() const { return path_; }
  const std::string& architecture() const { return architecture_; }
  const std::string& metadata() const { return metadata_; }
  int obs_dim() const { return obs_dim_; }
  int num_actions() const { return num_actions_; }

 private:
  std::string path_, architecture_, metadata_;
  std::unique_ptr<QNetwork> q_;
  std::unique_ptr<ActorCritic> ac_;
  int obs_dim_ = 0, num_actions_ = 0;
};

}  // namespace

void BindPolicy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("kind", &PyPolicy::kind)
      .def_property_readonly("path", &PyPolicy::path)
      .def_property_readonly("architecture", &PyPolicy::architecture)
      .def_property_readonly("metadata_json", &PyPolicy::metadata)
      .def_property_readonly("obs_dim", &PyPolicy::obs_dim)
      .def_property_readonly("num_actions", &PyPolicy::num_actions)
      .def("outputs", &PyPolicy::Outputs, py::arg("obs"))
      .def("values", &PyPolicy::Values, py::arg("obs"))
      .def("greedy", &PyPolicy::Greedy, py::arg("obs"))
      .def("parameters", &PyPolicy::Parameters);
}

}  // namespace wingman::python
