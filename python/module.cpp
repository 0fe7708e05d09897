// `wingman._core`: the C++ side of the Python package (python/wingman/ wraps it). Errors become
// Python exceptions: bad configuration, bad checkpoints and bad maps raise ValueError subclasses
// with the C++ message (what, which value).
#include <pybind11/pybind11.h>

#include "common/config.h"
#include "learner/nn/checkpoint.h"
#include "planner/maps.h"
#include "python/bindings.h"

namespace wingman::python {

AppConfig ResolveAppConfig(const std::string& file, const std::vector<std::string>& sets) {
  return ResolveConfig<AppConfig>(file, sets);
}

py::array_t<float, py::array::c_style | py::array::forcecast> ObsBatch(const py::array& obs,
                                                                       int obs_dim) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obs);
  if (!a) throw std::invalid_argument("observations: not convertible to a float32 array");
  const bool ok =
      (a.ndim() == 1 && a.shape(0) == obs_dim) || (a.ndim() == 2 && a.shape(1) == obs_dim);
  if (!ok) {
    std::string shape;
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
      shape += (i ? ", " : "") + std::to_string(a.shape(i));
    throw std::invalid_argument("observations of shape (" + shape + "): expected (B, " +
                                std::to_string(obs_dim) + ") or (" + std::to_string(obs_dim) +
                                ",)");
  }
  return a;
}

}  // namespace wingman::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace wingman::python;
  m.doc() = "Wingman's C++ core: the UAV environment, the planner, checkpoints and evaluations";
  py::register_exception<wingman::ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::register_exception<wingman::learner::nn::CheckpointError>(m, "CheckpointError",
                                                                PyExc_ValueError);
  py::register_exception<wingman::planner::MapError>(m, "MapError", PyExc_ValueError);
  BindEnv(m);
  BindPlanner(m);
  BindPolicy(m);
  BindEval(m);
}
