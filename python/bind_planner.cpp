// wingman._core planning functions: maps from the CLI's specs (planner/maps.h), FM² plus Ceres
// smoothing as `wingman plan` does it, and the scenario sets and stream cities (the scenarios
// the environments fly) as plain dicts of NumPy arrays.
#include <memory>

#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/path.h"
#include "planner/scenario_generator.h"
#include "planner/scenario_stream.h"
#include "planner/smoother.h"
#include "python/bindings.h"
#include "report/evaluation.h"

namespace wingman::python {
namespace {

py::array_t<double> PathArray(const planner::Path& path) {
  py::array_t<double> a({static_cast<py::ssize_t>(path.size()), py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (size_t i = 0; i < path.size(); ++i) {
    for (int k = 0; k < 3; ++k) w(i, k) = path[i][k];
  }
  return a;
}

Eigen::Vector3d Point(const std::vector<double>& p, const char* what) {
  if (p.size() != 3) {
    throw std::invalid_argument(std::string(what) + ": expected 3 coordinates (x, y, z), got " +
                                std::to_string(p.size()));
  }
  return {p[0], p[1], p[2]};
}

py::dict ScenarioDict(const planner::Scenario& s) {
  py::dict d;
  d["map"] = s.map_id;
  d["place"] = planner::ToString(s.place);
  d["start"] = std::vector<double>(s.start.data(), s.start.data() + 3);
  d["goal"] = std::vector<double>(s.goal.data(), s.goal.data() + 3);
  d["path"] = PathArray(s.slave_path);
  py::list masters;
  for (const auto& m : s.masters) {
    py::dict md;
    md["path"] = PathArray(m.path);
    md["speed"] = m.speed;
    md["start_offset"] = m.start_offset;
    masters.append(md);
  }
  d["masters"] = masters;
  d["conflict_point"] = std::vector<double>(s.conflict_point.data(), s.conflict_point.data() + 3);
  return d;
}

py::list ScenarioList(const std::vector<planner::Scenario>& scenarios) {
  py::list out;
  for (const auto& s : scenarios) out.append(ScenarioDict(s));
  return out;
}

// {status, message, path [N, 3] (smoothed, or the raw path resampled without smoothing),
//  raw_path [M, 3], length, smoothing}
py::dict Plan(const std::string& spec, const std::vector<double>& start_in,
              const std::vector<double>& goal_in, const std::vector<std::string>& sets_in,
              bool smooth) {
  std::vector<std::string> sets = sets_in;
  sets.push_back("map.spec=" + spec);
  if (!smooth) sets.push_back("planner.smoothing=false");
  const AppConfig config = ResolveAppConfig("", sets);
  std::string why;
  if (!config.planner.fm2.IsValid(&why) || !config.planner.smooth.IsValid(&why)) {
    throw ConfigError("invalid planner options: " + why);
  }
  const Eigen::Vector3d start = Point(start_in, "start"), goal = Point(goal_in, "goal");
  auto map = std::make_shared<const planner::VoxelMap>(planner::LoadMap(config.map));
  planner::Fm2Planner fm2(config.planner.fm2);
  planner::PlanSummary ms;
  planner::PlanResult plan;
  {
    py::gil_scoped_release release;
    ms = fm2.SetMap(map);
    plan = ms.ok() ? fm2.Plan(start, goal) : planner::PlanResult{ms, {}};
  }
  py::dict d;
  d["status"] = planner::ToString(plan.summary.status);
  d["message"] = plan.summary.message;
  d["raw_path"] = PathArray(plan.path);
  if (!plan.summary.ok()) {
    d["path"] = PathArray({});
    d["smoothing"] = "none";
    return d;
  }
  planner::Path final_path = planner::Resample(plan.path, config.planner.smooth.spacing);
  std::string smoothing = "off";
  if (config.planner.smoothing) {
    planner::SmoothResult s;
    {
      py::gil_scoped_release release;
      s = planner::SmoothPath(plan.path, *fm2.clearance(), config.planner.smooth);
    }
    smoothing = planner::ToString(s.summary.status);
    if (s.summary.ok()) final_path = std::move(s.path);
  }
  d["smoothing"] = smoothing;
  d["path"] = PathArray(final_path);
  d["length"] = planner::Length(final_path);
  d["collision_free"] = planner::CollisionFree(*map, final_path);
  return d;
}

// {spec, shape (nx, ny, nz), cell_size, occupied [nx, ny, nz] uint8 (1: building)}
py::dict LoadMap(const std::string& spec, const std::vector<std::string>& sets_in) {
  std::vector<std::string> sets = sets_in;
  sets.push_back("map.spec=" + spec);
  const AppConfig config = ResolveAppConfig("", sets);
  const planner::VoxelMap map = planner::LoadMap(config.map);
  // Cell (i, j, k) is at i + nx (j + ny k): C order (nz, ny, nx), shown as (nx, ny, nz).
  py::array_t<uint8_t> occ({map.nz(), map.ny(), map.nx()});
  std::copy(map.occupancy().begin(), map.occupancy().end(), occ.mutable_data());
  py::dict d;
  d["spec"] = spec;
  d["shape"] = py::make_tuple(map.nx(), map.ny(), map.nz());
  d["cell_size"] = map.cell_size();
  d["occupied"] = occ.attr("transpose")(2, 1, 0);
  d["description"] = map.Describe();
  return d;
}

py::list Scenarios(const std::string& set, const std::vector<std::string>& sets, uint64_t seed) {
  AppConfig config = ResolveAppConfig("", sets);
  config.seed = seed;
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  if (set == "train") return ScenarioList(library.Train());
  return ScenarioList(report::ScenariosOfSet(library, set));
}

py::list StreamCity(uint64_t index, uint64_t stream, const std::vector<std::string>& sets,
                    uint64_t seed) {
  const AppConfig config = ResolveAppConfig("", sets);
  std::vector<planner::Scenario> city;
  {
    py::gil_scoped_release release;
    city = planner::PlanStreamCity(ScenarioOptionsOf(config), seed, stream, index);
  }
  return ScenarioList(city);
}

}  // namespace

void BindPlanner(py::module_& m) {
  m.def("plan", &Plan, py::arg("map_spec"), py::arg("start"), py::arg("goal"), py::arg("sets"),
        py::arg("smooth") = true);
  m.def("load_map", &LoadMap, py::arg("map_spec"), py::arg("sets"));
  m.def("scenarios", &Scenarios, py::arg("set"), py::arg("sets"), py::arg("seed"));
  m.def("stream_city", &StreamCity, py::arg("index"), py::arg("stream"), py::arg("sets"),
        py::arg("seed"));
}

}  // namespace wingman::python
