// The pieces of the `wingman._core` extension module, one Bind* per file, and the helpers they
// share: the config tree from Python's {"key.path": value} overrides.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "common/app_config.h"

namespace wingman::python {

namespace py = pybind11;

// Defaults <- config file (optional) <- `sets` ("key.path=value", as `--set`); throws ConfigError
// naming the key and the value.
AppConfig ResolveAppConfig(const std::string& file, const std::vector<std::string>& sets);

// obs as a float32 [B, obs_dim] array (a [obs_dim] vector is one row); throws std::invalid_argument
// naming the shape when the last axis is not obs_dim.
py::array_t<float, py::array::c_style | py::array::forcecast> ObsBatch(const py::array& obs,
                                                                       int obs_dim);

void BindEnv(py::module_& m);
void BindPlanner(py::module_& m);
void BindPolicy(py::module_& m);
void BindEval(py::module_& m);

}  // namespace wingman::python
