// wingman._core.EnvBatch: worker::EnvBatch with NumPy views of its buffers.
//
// The arrays step() returns are views of the batch's own buffers (no copies): obs [E, obs_dim],
// reward [E], terminated [E], truncated [E], and in `info` final_obs [E, obs_dim] and the
// episode outcome [E] (0 while flying, else worker::Outcome: 1 goal, 2 building, 3 master,
// 4 out of map, 5 timeout), episode_return [E] and episode_length [E] (valid where an episode
// ended). The next step() overwrites them; copy what must outlive it. They are read-only, and
// each keeps the buffers it shows alive (a view never dangles).
//
// Auto-reset as EnvPool / SB3 VecEnv: an env whose episode ends in a step is reset in the same
// step; obs holds the first observation of its new episode and info["final_obs"] the last one of
// the finished episode (the s' to bootstrap a truncated episode from).
#include <memory>
#include <stdexcept>

#include "worker/training_scenarios.h"
#include "python/bindings.h"
#include "worker/env_batch.h"

namespace wingman::python {
namespace {

// The scenarios of one set of the config: "train" (the training feed: library or stream, with the
// training variation, as `wingman train`), or an evaluation set of the library flown as the env
// section says (validation, held_out, held_out_maps).
struct Scenarios {
  std::shared_ptr<worker::ScenarioFeed> feed;
};

Scenarios MakeScenarios(const AppConfig& config, const std::string& set) {
  if (set == "train") return {worker::MakeTrainingFeed(config, 0)};
  if (set == "validation") {
    planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
    auto scenarios = worker::MakeEnvScenarios(library.Validation(), config.env);
    return {std::make_shared<worker::ScenarioFeed>(scenarios)};
  }
  if (set == "held_out" || set == "held_out_maps") {
    planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
    return {std::make_shared<worker::ScenarioFeed>(worker::MakeScenarioSet(library, config, set))};
  }
  throw std::invalid_argument("scenario set '" + set +
                              "': use train, validation, held_out or held_out_maps");
}

worker::ScenarioOrder ParseOrder(const std::string& order) {
  if (order == "random") return worker::ScenarioOrder::kRandom;
  if (order == "cycle") return worker::ScenarioOrder::kCycle;
  throw std::invalid_argument("order '" + order + "': use random or cycle");
}

// What a batch's arrays show: the batch and the per-step episode results. Views share it, so a
// view outlives a reset(seed) (which makes a new one) or the Python object without dangling.
struct BatchState {
  BatchState(std::shared_ptr<worker::ScenarioFeed> feed, int num_envs, uint64_t seed,
             worker::ScenarioOrder order)
      : batch(std::move(feed), num_envs, seed, order),
        outcome(num_envs, 0),
        episode_return(num_envs, 0.0f),
        episode_length(num_envs, 0) {}
  worker::EnvBatch batch;
  std::vector<uint8_t> outcome;         // [E] worker::Outcome of the episode that ended, 0 if none
  std::vector<float> episode_return;    // [E]
  std::vector<int32_t> episode_length;  // [E]
};

// A read-only array over `data` that keeps `state` alive.
template <class T>
py::array View(const T* data, std::vector<py::ssize_t> shape,
               const std::shared_ptr<BatchState>& state) {
  py::capsule owner(new std::shared_ptr<BatchState>(state),
                    [](void* p) { delete static_cast<std::shared_ptr<BatchState>*>(p); });
  py::array a(py::dtype::of<T>(), std::move(shape), {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

std::string ShapeText(const py::array& a) {
  std::string s;
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s;
}

class PyEnvBatch {
 public:
  PyEnvBatch(int num_envs, uint64_t seed, const std::vector<std::string>& sets,
             const std::string& file, const std::string& set, const std::string& order)
      : config_(ResolveAppConfig(file, sets)), order_(ParseOrder(order)) {
    if (num_envs < 1)
      throw std::invalid_argument("num_envs = " + std::to_string(num_envs) + ": must be >= 1");
    feed_ = MakeScenarios(config_, set).feed;
    num_envs_ = num_envs;
    Seed(seed);
  }

  int num_envs() const { return num_envs_; }
  int obs_dim() const { return state_->batch.obs_dim(); }
  const AppConfig& config() const { return config_; }

  // A new batch on the same scenarios, env e seeded from seed + e.
  void Seed(uint64_t seed) {
    state_ = std::make_shared<BatchState>(feed_, num_envs_, seed, order_);
  }

  py::tuple Reset(py::object seed) {
    if (!seed.is_none()) Seed(seed.cast<uint64_t>());
    state_->batch.Reset();
    std::fill(state_->outcome.begin(), state_->outcome.end(), 0);
    return py::make_tuple(View(state_->batch.obs(), {num_envs_, obs_dim()}, state_), py::dict());
  }

  py::tuple Step(const py::array& actions_in) {
    auto actions =
        py::array_t<int32_t, py::array::c_style | py::array::forcecast>::ensure(actions_in);
    if (!actions || actions.ndim() != 1 || actions.shape(0) != num_envs_) {
      throw std::invalid_argument("actions: expected an integer array of shape (" +
                                  std::to_string(num_envs_) + ",), got " +
                                  (actions ? "shape (" + ShapeText(actions) + ")" : "no array"));
    }
    BatchState& st = *state_;
    st.batch.Step(std::span<const int32_t>(actions.data(), num_envs_));
    // Finished episodes come in environment order (EnvBatch::Step), one per ended env.
    std::vector<worker::EpisodeRecord> records = st.batch.TakeFinished();
    size_t k = 0;
    const uint8_t* term = st.batch.terminal();
    const uint8_t* trunc = st.batch.truncated();
    for (int e = 0; e < num_envs_; ++e) {
      if (!(term[e] | trunc[e])) {
        st.outcome[e] = 0;
        continue;
      }
      if (k >= records.size())
        throw std::logic_error("EnvBatch: fewer finished episodes than ended envs");
      const worker::EpisodeRecord& r = records[k++];
      st.outcome[e] = static_cast<uint8_t>(r.outcome);
      st.episode_return[e] = r.episode_return;
      st.episode_length[e] = static_cast<int32_t>(r.length);
    }
    const py::ssize_t n = num_envs_, d = obs_dim();
    py::dict info;
    info["final_obs"] = View(st.batch.final_obs(), {n, d}, state_);
    info["outcome"] = View(st.outcome.data(), {n}, state_);
    info["episode_return"] = View(st.episode_return.data(), {n}, state_);
    info["episode_length"] = View(st.episode_length.data(), {n}, state_);
    return py::make_tuple(
        View(st.batch.obs(), {n, d}, state_), View(st.batch.reward(), {n}, state_),
        View(reinterpret_cast<const bool*>(st.batch.terminal()), {n}, state_),
        View(reinterpret_cast<const bool*>(st.batch.truncated()), {n}, state_), info);
  }

  py::dict Counts() const {
    py::dict d;
    const worker::OutcomeCounts& c = state_->batch.counts();
    for (int o = 1; o < worker::kNumOutcomes; ++o) {
      d[worker::ToString(static_cast<worker::Outcome>(o))] = c.n[o];
    }
    d["episodes"] = c.episodes();
    d["env_steps"] = state_->batch.env_steps();
    return d;
  }

  // The scenario env e flies now: {index, name, map, place, start, goal}.
  py::dict Scenario(int e) const {
    if (e < 0 || e >= num_envs_) {
      throw std::out_of_range("env " + std::to_string(e) + ": the batch has " +
                              std::to_string(num_envs_));
    }
    const worker::UavEnv& env = state_->batch.env(e);
    if (env.step() == 0 && env.done()) throw std::logic_error("scenario(): call reset() first");
    const planner::Scenario& sc = *env.scenario().source;
    py::dict d;
    d["index"] = env.scenario_index();
    d["name"] = env.scenario().name;
    d["map"] = sc.map_id;
    d["place"] = planner::ToString(sc.place);
    d["start"] = std::vector<double>(sc.start.data(), sc.start.data() + 3);
    d["goal"] = std::vector<double>(sc.goal.data(), sc.goal.data() + 3);
    return d;
  }

 private:
  AppConfig config_;
  worker::ScenarioOrder order_;
  std::shared_ptr<worker::ScenarioFeed> feed_;
  int num_envs_ = 0;
  std::shared_ptr<BatchState> state_;
};

}  // namespace

void BindEnv(py::module_& m) {
  py::class_<PyEnvBatch>(m, "EnvBatch")
      .def(py::init<int, uint64_t, const std::vector<std::string>&, const std::string&,
                    const std::string&, const std::string&>(),
           py::arg("num_envs"), py::arg("seed"), py::arg("sets"), py::arg("config_file"),
           py::arg("set"), py::arg("order"))
      .def_property_readonly("num_envs", &PyEnvBatch::num_envs)
      .def_property_readonly("obs_dim", &PyEnvBatch::obs_dim)
      .def_property_readonly("num_actions", [](const PyEnvBatch&) { return worker::kNumActions; })
      .def("reset", &PyEnvBatch::Reset, py::arg("seed") = py::none())
      .def("step", &PyEnvBatch::Step, py::arg("actions"))
      .def("counts", &PyEnvBatch::Counts)
      .def("scenario", &PyEnvBatch::Scenario, py::arg("env"))
      .def_property_readonly("observation",
                             [](const PyEnvBatch& b) { return b.config().env.observation; });
  py::list outcomes;
  for (int o = 0; o < worker::kNumOutcomes; ++o)
    outcomes.append(worker::ToString(static_cast<worker::Outcome>(o)));
  m.attr("OUTCOMES") = py::tuple(outcomes);
  py::list pitch;
  for (float p : worker::kPitchDegrees) pitch.append(p);
  m.attr("PITCH_DEGREES") = py::tuple(pitch);
}

}  // namespace wingman::python
