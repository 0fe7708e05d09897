// wingman._core evaluation: an evaluation set or the test tiers (report/evaluation.h,
// report/tiers.h) flown with a checkpoint, as `wingman eval --json` does, or with a Python
// callable policy(obs [E, obs_dim] float32) -> actions [E] on the same episodes. Returns the same
// JSON objects, as text (the Python side parses them).
#include <nlohmann/json.hpp>

#include "report/run_eval.h"
#include "python/bindings.h"
#include "report/evaluation.h"
#include "report/tiers.h"

namespace wingman::python {
namespace {

// A Python callable as a deterministic evaluation policy (called with the GIL held).
class CallablePolicy final : public learner::ActingPolicy {
 public:
  CallablePolicy(py::function fn, int obs_dim, std::string name)
      : fn_(std::move(fn)), obs_dim_(obs_dim), name_(std::move(name)) {}
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return worker::kNumActions; }
  void Act(const float* obs, int num_envs, int32_t* actions) override {
    py::array_t<float> view(
        {static_cast<py::ssize_t>(num_envs), static_cast<py::ssize_t>(obs_dim_)}, obs);
    py::object result = fn_(view);
    auto a = py::array_t<int32_t, py::array::c_style | py::array::forcecast>::ensure(result);
    if (!a || a.size() != num_envs) {
      throw std::invalid_argument(
          "policy(obs): expected " + std::to_string(num_envs) +
          " integer actions for obs of shape (" + std::to_string(num_envs) + ", " +
          std::to_string(obs_dim_) + "), got " +
          (a ? std::to_string(a.size()) + " values" : std::string("no array")));
    }
    std::copy(a.data(), a.data() + num_envs, actions);
  }
  std::string architecture() const override { return name_; }

 private:
  py::function fn_;
  int obs_dim_;
  std::string name_;
};

int ObsDimOf(const AppConfig& config) {
  if (config.env.observation == "thesis") return worker::kThesisObsDim;
  if (config.env.observation == "sensing") return worker::kSensingObsDim;
  return worker::kLocalObsDim;
}

report::PolicyFactory Factory(const py::object& policy, const AppConfig& config) {
  if (py::isinstance<py::str>(policy)) {
    const std::string path = policy.cast<std::string>();
    return [path](int envs) { return report::LoadPolicy(path, envs); };
  }
  if (!PyCallable_Check(policy.ptr())) {
    throw std::invalid_argument(
        "policy: expected a checkpoint path or a callable obs -> actions, got " +
        py::repr(policy).cast<std::string>());
  }
  py::function fn = policy.cast<py::function>();
  const int obs_dim = ObsDimOf(config);
  const std::string name = py::repr(policy).cast<std::string>();
  return [fn, obs_dim, name](int) { return std::make_unique<CallablePolicy>(fn, obs_dim, name); };
}

std::string EvaluateSet(const py::object& policy, std::string set, int64_t episodes, int envs,
                        const std::vector<std::string>& sets, const std::string& file) {
  const AppConfig config = ResolveAppConfig(file, sets);
  if (set.empty()) {  // the config's eval.set, named as `wingman eval` names it
    if (config.eval.set == "train") {
      throw ConfigError(
          "eval.set = 'train': evaluations fly held-out scenarios only; give set=...");
    }
    set = config.eval.set == "held_out_maps" ? "unseen-maps"
          : config.eval.set == "validation"  ? "validation"
                                             : "held-out";
  }
  if (episodes <= 0) episodes = config.eval.episodes;
  if (envs <= 0) envs = config.eval.envs;
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  const std::vector<planner::Scenario> scenarios =
      planner::EvenlySpread(report::ScenariosOfSet(library, set), episodes);
  const int64_t flown = std::min<int64_t>(episodes, static_cast<int64_t>(scenarios.size()));
  const int e = static_cast<int>(std::clamp<int64_t>(envs, 1, std::max<int64_t>(flown, 1)));
  auto p = Factory(policy, config)(e);
  const report::EvalReport r =
      report::EvaluateScenarios(*p, scenarios, config.env, episodes, e, config.seed + 7777, set);
  nlohmann::json j = r.ToJson(scenarios);
  if (py::isinstance<py::str>(policy)) j["checkpoint"] = policy.cast<std::string>();
  j["architecture"] = p->architecture();
  for (auto& ex : j["examples"]) {
    for (const char* k : {"flown", "master", "planned"}) ex.erase(k);
  }
  return j.dump();
}

std::string EvaluateTiers(const py::object& policy, const std::string& tier, int64_t episodes,
                          int envs, const std::vector<std::string>& sets, const std::string& file,
                          const std::vector<std::string>& maps) {
  const AppConfig config = ResolveAppConfig(file, sets);
  if (episodes <= 0) episodes = config.eval.episodes;
  if (envs <= 0) envs = config.eval.envs;
  const std::vector<std::string> names = report::ResolveTiers({tier}, ScenarioOptionsOf(config));
  report::TierRequest request = report::TierRequestOf(config, episodes);
  if (!maps.empty()) {
    request.maps = report::DefaultT4Maps();
    request.maps.insert(request.maps.end(), maps.begin(), maps.end());
  }
  nlohmann::json out = report::EvaluateTiers(request, names, Factory(policy, config), envs);
  if (py::isinstance<py::str>(policy)) {
    for (auto& t : out) t["checkpoint"] = policy.cast<std::string>();
  }
  return out.dump();
}

}  // namespace

void BindEval(py::module_& m) {
  m.def("evaluate_set", &EvaluateSet, py::arg("policy"), py::arg("set"), py::arg("episodes"),
        py::arg("envs"), py::arg("sets"), py::arg("config_file"));
  m.def("evaluate_tiers", &EvaluateTiers, py::arg("policy"), py::arg("tier"), py::arg("episodes"),
        py::arg("envs"), py::arg("sets"), py::arg("config_file"), py::arg("maps"));
  m.def("tier_names", [] { return report::TierNames(); });
  m.def("eval_set_names", [] { return report::EvalSetNames(); });
}

}  // namespace wingman::python
