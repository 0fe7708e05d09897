#include "report/evaluation.h"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "common/run_dir.h"
#include "learner/evaluation.h"
#include "learner/nn/actor_critic.h"
#include "learner/nn/checkpoint.h"
#include "learner/nn/network.h"
#include "planner/path.h"
#include "planner/svg.h"
#include "worker/baselines.h"
#include "worker/env_batch.h"
#include "worker/oracle.h"
#include "worker/prepared_scenario.h"

namespace wingman::report {
namespace fs = std::filesystem;
namespace nn = learner::nn;
using planner::ConflictPlace;

namespace {

// A scripted baseline or the oracle: actions from the batch's state, not from the observation.
class BaselinePolicy final : public learner::ActingPolicy {
 public:
  using Actor = std::function<void(worker::EnvBatch&, std::span<int32_t>)>;
  BaselinePolicy(Actor act, std::string name, int obs_dim)
      : act_(std::move(act)), name_(std::move(name)), obs_dim_(obs_dim) {}
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return worker::kNumActions; }
  void Bind(VecEnv& env) override {
    batch_ = dynamic_cast<worker::EnvBatch*>(&env);
    if (!batch_)
      throw std::invalid_argument("baseline '" + name_ + "' flies the UAV environment only");
  }
  void Act(const float*, int num_envs, int32_t* actions) override {
    if (!batch_) throw std::logic_error("BaselinePolicy: Act before Bind");
    act_(*batch_, std::span<int32_t>(actions, num_envs));
  }
  std::string architecture() const override { return "baseline " + name_; }

 private:
  Actor act_;
  std::string name_;
  int obs_dim_;
  worker::EnvBatch* batch_ = nullptr;
};

int PlaceIndex(ConflictPlace p) {
  return p == ConflictPlace::kNearStart ? 0 : p == ConflictPlace::kMiddle ? 1 : 2;
}

nlohmann::json CountsJson(const worker::OutcomeCounts& c) {
  nlohmann::json j = {{"episodes", c.episodes()}};
  for (int k = 1; k < worker::kNumOutcomes; ++k) {
    j[worker::ToString(static_cast<worker::Outcome>(k))] = c.n[k];
  }
  j["success_rate"] = c.episodes() ? double(c[worker::Outcome::kGoal]) / c.episodes() : 0.0;
  return j;
}

nlohmann::json PathJson(const planner::Path& path) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : path) a.push_back({p.x(), p.y(), p.z()});
  return a;
}

}  // namespace

std::unique_ptr<learner::ActingPolicy> MakeBaselinePolicy(const std::string& name, int obs_dim) {
  if (name == "oracle") {  // worker/oracle.h: a search per episode with the masters' motion known
    auto oracle = std::make_shared<worker::OracleActor>(worker::kAvoidableCheck);
    return std::make_unique<BaselinePolicy>(
        [oracle](worker::EnvBatch& batch, std::span<int32_t> actions) { oracle->Act(batch, actions); }, name,
        obs_dim);
  }
  worker::Baseline b;
  if (!worker::ParseBaseline(name, &b)) {
    throw std::invalid_argument("unknown baseline '" + name + "' (use straight, avoider, oracle or random)");
  }
  return std::make_unique<BaselinePolicy>(
      [b](worker::EnvBatch& batch, std::span<int32_t> actions) { worker::BaselineActions(b, batch, actions); }, name,
      obs_dim);
}

std::unique_ptr<learner::ActingPolicy> LoadPolicy(const fs::path& checkpoint, int num_envs) {
  const nn::Checkpoint ckpt = nn::ReadCheckpoint(checkpoint);
  if (ckpt.architecture.rfind("mlp-", 0) == 0) {
    auto policy =
        std::make_unique<learner::GreedyQPolicy>(nn::NetworkSpec::Parse(ckpt.architecture));
    policy->net().SetParameters(ckpt.params);
    return policy;
  }
  if (ckpt.architecture.rfind("ac-", 0) == 0) {
    nn::ActorCritic net(nn::ActorCriticSpec::Parse(ckpt.architecture));
    net.SetParameters(ckpt.params);
    return std::make_unique<learner::GreedyActorCriticPolicy>(net, num_envs);
  }
  throw std::invalid_argument(checkpoint.string() + ": unknown network architecture '" +
                              ckpt.architecture + "'");
}

fs::path FindCheckpoint(const fs::path& run_dir) {
  const fs::path dir = run_dir / "checkpoints";
  if (!fs::is_directory(dir)) return {};
  for (const char* name : {"final.wnet", "final.ckpt"}) {
    if (fs::exists(dir / name)) return dir / name;
  }
  fs::path best;
  fs::file_time_type newest{};
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".wnet" && e.path().extension() != ".ckpt") continue;
    if (best.empty() || e.last_write_time() > newest) best = e.path(), newest = e.last_write_time();
  }
  return best;
}

fs::path TierCheckpoint(const fs::path& run_dir) {
  const fs::path best = run_dir / "checkpoints" / "best.wnet";
  return fs::exists(best) ? best : FindCheckpoint(run_dir);
}

std::vector<planner::Scenario> ScenariosOfSet(planner::ScenarioLibrary& library,
                                              const std::string& set) {
  if (set == "validation") return library.Validation();
  if (set == "held-out") return library.HeldOut();
  if (set == "unseen-maps") return library.HeldOutMaps();
  ConflictPlace place;
  if (!planner::ParseConflictPlace(set, &place)) {
    throw std::invalid_argument("evaluation set '" + set +
                                "' is not one of held-out, unseen-maps, near-start, middle, near-goal");
  }
  std::vector<planner::Scenario> out;
  for (const auto& s : library.HeldOut()) {
    if (s.place == place) out.push_back(s);
  }
  return out;
}

EvalReport EvaluateScenarios(learner::ActingPolicy& policy,
                             const std::vector<planner::Scenario>& scenarios,
                             worker::EnvOptions env_options, int64_t episodes, int num_envs,
                             uint64_t seed, const std::string& set_name) {
  if (scenarios.empty()) throw std::invalid_argument("evaluation set '" + set_name + "' has no scenarios");
  episodes = std::min<int64_t>(episodes, static_cast<int64_t>(scenarios.size()));
  if (episodes < 1) throw std::invalid_argument("evaluation: episodes must be >= 1");
  env_options.path_record_every = 1;  // the whole flown path, for its length
  const int E = static_cast<int>(std::clamp<int64_t>(num_envs, 1, episodes));
  auto prepared = worker::MakeEnvScenarios(scenarios, env_options);
  // Env e flies scenarios e, e + E, ...: the evaluation's episode i is scenario i.
  worker::EnvBatch batch(prepared, E, seed, worker::ScenarioOrder::kCycle);
  if (batch.obs_dim() != policy.obs_dim()) {
    throw std::invalid_argument("evaluation: the environment's observation has " +
                                std::to_string(batch.obs_dim()) + " values (env.observation = " +
                                env_options.observation + "), the policy '" + policy.architecture() +
                                "' expects " + std::to_string(policy.obs_dim()));
  }
  EvalReport report;
  report.set = set_name;
  double sep_sum = 0, ratio_sum = 0, flown_sum = 0, planned_sum = 0;
  int64_t ratio_n = 0;
  const learner::EvalResult result =
      learner::Evaluate(policy, batch, episodes, [&](const EpisodeEnd& end, int64_t i) {
        EpisodeTrace t;
        t.scenario = static_cast<size_t>(i);
        t.outcome = static_cast<worker::Outcome>(end.outcome);
        t.episode_return = end.episode_return;
        t.length = end.length;
        t.min_separation = end.min_separation;
        report.counts.Add(t.outcome);
        report.by_place[PlaceIndex(scenarios.at(t.scenario).place)].Add(t.outcome);
        sep_sum += t.min_separation;
        report.min_separation = report.min_separation < 0
                                    ? t.min_separation
                                    : std::min<double>(report.min_separation, t.min_separation);
        for (size_t k = 0; k + 2 < end.path.size(); k += 3)
          t.path.emplace_back(end.path[k], end.path[k + 1], end.path[k + 2]);
        t.flown_length = planner::Length(t.path);
        t.planned_length = planner::Length(scenarios.at(t.scenario).slave_path);
        if (t.outcome == worker::Outcome::kGoal && t.planned_length > 0) {
          ratio_sum += t.flown_length / t.planned_length;
          flown_sum += t.flown_length;
          planned_sum += t.planned_length;
          ++ratio_n;
        }
        report.episodes_flown.push_back(std::move(t));
      });
  report.episodes = result.episodes;
  report.mean_return = result.mean_return;
  report.mean_min_separation = sep_sum / report.episodes;
  if (ratio_n) {
    report.path_length_ratio = ratio_sum / ratio_n;
    report.mean_flown_length = flown_sum / ratio_n;
    report.mean_planned_length = planned_sum / ratio_n;
  }
  return report;
}

nlohmann::json EvalReport::ToJson(const std::vector<planner::Scenario>& scenarios) const {
  nlohmann::json j = CountsJson(counts);
  j["set"] = set;
  j["episodes"] = episodes;
  j["mean_return"] = mean_return;
  j["min_separation"] = min_separation;
  j["mean_min_separation"] = mean_min_separation;
  const auto or_null = [](double v) { return v >= 0 ? nlohmann::json(v) : nlohmann::json(); };
  j["path_length_ratio"] = or_null(path_length_ratio);
  j["path_length"] = or_null(mean_flown_length);
  j["fm2_path_length"] = or_null(mean_planned_length);
  const char* places[3] = {"near-start", "middle", "near-goal"};
  for (int p = 0; p < 3; ++p) {
    if (by_place[p].episodes()) j["by_place"][places[p]] = CountsJson(by_place[p]);
  }
  nlohmann::json examples = nlohmann::json::array();
  const auto picks = PickExamples(scenarios);
  for (int p = 0; p < 3; ++p) {
    const EpisodeTrace* pick = picks[p];
    if (!pick) continue;
    const planner::Scenario& s = scenarios.at(pick->scenario);
    examples.push_back({{"place", places[p]},
                        {"scenario", pick->scenario},
                        {"map_id", s.map_id},
                        {"outcome", worker::ToString(pick->outcome)},
                        {"return", pick->episode_return},
                        {"steps", pick->length},
                        {"min_separation", pick->min_separation},
                        {"flown_length", pick->flown_length},
                        {"planned_length", pick->planned_length},
                        {"flown", PathJson(pick->path)},
                        {"master", PathJson(s.masters.at(0).path)},
                        {"planned", PathJson(s.slave_path)}});
  }
  j["examples"] = examples;
  return j;
}

std::array<const EpisodeTrace*, 3> EvalReport::PickExamples(
    const std::vector<planner::Scenario>& scenarios) const {
  std::array<const EpisodeTrace*, 3> picks{};
  std::array<bool, 3> goal{};
  for (const EpisodeTrace& t : episodes_flown) {
    const int p = PlaceIndex(scenarios.at(t.scenario).place);
    if (goal[p]) continue;
    if (!picks[p] || t.outcome == worker::Outcome::kGoal) picks[p] = &t;
    goal[p] = t.outcome == worker::Outcome::kGoal;
  }
  return picks;
}

nlohmann::json EvaluateCheckpoint(const EvalRequest& request, const fs::path& out_dir) {
  planner::ScenarioLibrary library(request.scenarios, request.seed);
  return EvaluateCheckpoint(request, library, out_dir);
}

nlohmann::json EvaluateCheckpoint(const EvalRequest& request, planner::ScenarioLibrary& library,
                                  const fs::path& out_dir) {
  // Fewer episodes than scenarios: an even spread over the set (every place), not its head.
  const std::vector<planner::Scenario> scenarios =
      planner::EvenlySpread(ScenariosOfSet(library, request.set), request.episodes);
  // EvaluateScenarios steps min(envs, episodes flown) environments: the policy is made for as many.
  const int64_t flown = std::min<int64_t>(request.episodes, static_cast<int64_t>(scenarios.size()));
  const int envs = static_cast<int>(std::clamp<int64_t>(request.envs, 1, std::max<int64_t>(flown, 1)));
  auto policy = LoadPolicy(request.checkpoint, envs);
  const EvalReport report = EvaluateScenarios(*policy, scenarios, request.env, request.episodes, envs,
                                              request.seed + 7777, request.set);
  nlohmann::json j = report.ToJson(scenarios);
  j["checkpoint"] = request.checkpoint.string();
  j["architecture"] = policy->architecture();
  if (out_dir.empty()) return j;
  fs::create_directories(out_dir);
  const char* places[3] = {"near-start", "middle", "near-goal"};
  const auto picks = report.PickExamples(scenarios);
  for (int p = 0; p < 3; ++p) {
    if (!picks[p]) continue;
    const std::string file = request.set + "-" + places[p] + ".svg";
    const std::string title = std::string("conflict ") + places[p] + ": " +
                              worker::ToString(picks[p]->outcome) + " (" + request.set + " scenario " +
                              std::to_string(picks[p]->scenario) + ")";
    WriteFileAtomic(out_dir / file, RenderExampleSvg(scenarios.at(picks[p]->scenario), *picks[p], title));
    for (auto& example : j["examples"]) {
      if (example["place"] == places[p]) example["svg"] = file;
    }
  }
  WriteFileAtomic(out_dir / (request.set + ".json"), j.dump(2) + "\n");
  return j;
}

std::string RenderExampleSvg(const planner::Scenario& scenario, const EpisodeTrace& trace,
                             const std::string& title) {
  std::vector<planner::SvgLayer> layers;
  for (const auto& m : scenario.masters) layers.push_back({m.path, "#d62728", "master path", false, 1.5});
  if (!scenario.slave_raw_path.empty())
    layers.push_back({scenario.slave_raw_path, "#7f7f7f", "FM² path (raw)", true, 1.0});
  layers.push_back({scenario.slave_path, "#1f77b4", "smoothed FM² path", true, 1.5});
  layers.push_back({trace.path, "#2ca02c", std::string("flown (") + worker::ToString(trace.outcome) + ")", false, 2.0});
  std::vector<planner::SvgMarker> markers = {{scenario.start, "#1f77b4", "start"},
                                             {scenario.goal, "#2ca02c", "goal"},
                                             {scenario.conflict_point, "#d62728", "conflict"}};
  return planner::RenderSvg(*scenario.map, layers, markers, title);
}

}  // namespace wingman::report
