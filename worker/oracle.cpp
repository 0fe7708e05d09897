#include "worker/oracle.h"

#include "worker/baselines.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

namespace wingman::worker {
namespace {

struct Node {
  float s, h;
  int32_t parent;  // index into the previous layer's nodes (-1 at the root)
  int8_t action;
};

}  // namespace

bool OracleOptions::IsValid(std::string* error) const {
  if (!(cell > 0.0f) || !std::isfinite(cell)) {
    if (error) *error = "oracle cell must be positive and finite, got " + std::to_string(cell);
    return false;
  }
  if (beam < 1) {
    if (error) *error = "oracle beam must be at least 1, got " + std::to_string(beam);
    return false;
  }
  return true;
}

OracleSummary SolveEpisode(const UavEnv& env, const OracleOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("SolveEpisode: " + error);
  if (env.done()) throw std::logic_error("SolveEpisode: the episode has ended (or not begun)");
  OracleSummary summary;
  const int max_steps = env.scenario().max_steps;
  const float inv_cell = 1.0f / options.cell;
  std::vector<std::vector<Node>> layers;  // layers[k]: states after k steps from the root
  layers.push_back({Node{env.arclength(), env.offset(), -1, -1}});
  std::unordered_set<int64_t> seen;
  std::vector<Node> next;
  for (int t = env.step(); t < max_steps && !layers.back().empty(); ++t) {
    const std::vector<Node>& layer = layers.back();
    next.clear();
    seen.clear();
    for (int32_t i = 0; i < static_cast<int32_t>(layer.size()); ++i) {
      for (int a = kNumActions - 1; a >= 0; --a) {
        float s2, h2;
        const Outcome o = env.Transition(layer[i].s, layer[i].h, t, a, &s2, &h2);
        ++summary.expanded;
        if (o == Outcome::kGoal) {
          summary.solved = true;
          summary.actions.push_back(a);
          for (int32_t k = static_cast<int32_t>(layers.size()) - 1, j = i; k > 0; --k) {
            summary.actions.push_back(layers[k][j].action);
            j = layers[k][j].parent;
          }
          std::reverse(summary.actions.begin(), summary.actions.end());
          return summary;
        }
        if (o != Outcome::kNone) continue;
        const int64_t key = (static_cast<int64_t>(std::lround(s2 * inv_cell)) << 32) ^
                            static_cast<int64_t>(static_cast<uint32_t>(std::lround(h2 * inv_cell)));
        if (seen.insert(key).second) next.push_back(Node{s2, h2, i, static_cast<int8_t>(a)});
      }
    }
    if (static_cast<int>(next.size()) > options.beam) {
      std::nth_element(next.begin(), next.begin() + options.beam, next.end(),
                       [](const Node& x, const Node& y) {
                         return x.s != y.s ? x.s > y.s : std::abs(x.h) < std::abs(y.h);
                       });
      next.resize(static_cast<size_t>(options.beam));
    }
    layers.push_back(next);
  }
  return summary;
}

}  // namespace wingman::worker

namespace wingman::worker {

void OracleActor::Act(EnvBatch& batch, std::span<int32_t> actions) {
  if (static_cast<int>(actions.size()) != batch.num_envs()) {
    throw std::invalid_argument("OracleActor::Act: " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(batch.num_envs()) + " envs");
  }
  plans_.resize(static_cast<size_t>(batch.num_envs()));
  for (int e = 0; e < batch.num_envs(); ++e) {
    const UavEnv& env = batch.env(e);
    Plan& plan = plans_[static_cast<size_t>(e)];
    const int t = env.step();
    // A new episode (step 0, or another scenario): search again.
    if (t == 0 || plan.scenario != &env.scenario() || t < plan.first_step) {
      const OracleSummary s = SolveEpisode(env, options_);
      plan = Plan{&env.scenario(), t, s.actions, s.solved};
      ++searched_;
      solved_ += s.solved ? 1 : 0;
    }
    const size_t k = static_cast<size_t>(t - plan.first_step);
    actions[e] = plan.solved && k < plan.actions.size() ? plan.actions[k] : AvoiderAction(env);
  }
}

}  // namespace wingman::worker

namespace wingman::worker {

std::vector<planner::Scenario> KeepAvoidable(std::vector<planner::Scenario> scenarios, EnvOptions env,
                                             AvoidableSummary* summary, const OracleOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  AvoidableSummary local;
  AvoidableSummary& s = summary ? *summary : local;
  if (scenarios.empty()) return scenarios;
  env.master_speed_scale = {1.0, 1.0};
  env.timing_jitter = 0.0;
  env.sensing_noise = 0.0;
  env.sensing_miss = 0.0;
  env.sensing_delay = 0;
  env.path_record_every = 1000;
  const auto prepared = MakeEnvScenarios(scenarios, env);
  UavEnv uav(prepared, 1, 0);
  std::vector<float> obs(static_cast<size_t>(prepared->obs_dim()));
  std::vector<planner::Scenario> kept;
  kept.reserve(scenarios.size());
  for (size_t i = 0; i < scenarios.size(); ++i) {
    uav.ResetTo(i, obs.data());
    const OracleSummary o = SolveEpisode(uav, options);
    ++s.checked;
    s.expanded += o.expanded;
    if (o.solved) {
      kept.push_back(std::move(scenarios[i]));
    } else {
      ++s.rejected;
    }
  }
  s.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return kept;
}

}  // namespace wingman::worker
