#include "learner/evaluation.h"

#include <algorithm>
#include <stdexcept>

namespace wingman::learner {

OutcomeTally::OutcomeTally(std::span<const char* const> outcome_names)
    : names(outcome_names.begin(), outcome_names.end()), counts(outcome_names.size(), 0) {}

void OutcomeTally::Add(int outcome) {
  if (outcome < 0 || outcome >= static_cast<int>(counts.size())) {
    throw std::out_of_range("episode outcome " + std::to_string(outcome) +
                            ": the environment names " + std::to_string(counts.size()) +
                            " outcome codes");
  }
  ++counts[outcome];
}

nlohmann::json OutcomeTally::ToJson() const {
  nlohmann::json j = nlohmann::json::object();
  for (size_t k = 1; k < counts.size(); ++k) j[names[k]] = counts[k];
  return j;
}

nlohmann::json EvalResult::ToJson() const {
  nlohmann::json j = {{"episodes", episodes}};
  j.update(outcomes.ToJson());
  j["success_rate"] = success_rate();
  j["mean_return"] = mean_return;
  if (min_separation >= 0) j["min_separation"] = min_separation;
  return j;
}

EvalResult Evaluate(ActingPolicy& policy, VecEnv& env, int64_t episodes,
                    const EpisodeObserver& observer) {
  if (episodes < 1) {
    throw std::invalid_argument("Evaluate: episodes must be >= 1, got " + std::to_string(episodes));
  }
  policy.Bind(env);
  if (env.obs_dim() != policy.obs_dim() || env.num_actions() != policy.num_actions()) {
    throw std::invalid_argument(
        "Evaluate: the environment has obs_dim " + std::to_string(env.obs_dim()) + " and " +
        std::to_string(env.num_actions()) + " actions, the policy '" + policy.architecture() +
        "' expects obs_dim " + std::to_string(policy.obs_dim()) + " and " +
        std::to_string(policy.num_actions()) + " actions");
  }
  const int E = env.num_envs();
  std::vector<int64_t> quota(E), done(E, 0);  // [E] episodes env e counts, and has counted
  for (int e = 0; e < E; ++e) quota[e] = e < episodes ? (episodes - e + E - 1) / E : 0;
  std::vector<int32_t> actions(E);
  std::vector<EpisodeEnd> ended;
  EvalResult result;
  result.outcomes = OutcomeTally(env.outcome_names());
  double return_sum = 0;
  env.Reset();
  for (int e = 0; e < E; ++e) policy.EndEpisode(e);  // every env begins an episode
  while (result.episodes < episodes) {
    policy.Act(env.obs(), E, actions.data());
    env.Step(actions);
    ended.clear();
    env.TakeEnded(&ended);
    for (const EpisodeEnd& end : ended) {
      policy.EndEpisode(end.env);
      if (done[end.env] >= quota[end.env]) continue;  // beyond this env's share
      const int64_t episode = end.env + done[end.env]++ * E;
      ++result.episodes;
      result.successes += end.success;
      result.outcomes.Add(end.outcome);
      return_sum += end.episode_return;
      if (end.min_separation >= 0) {
        result.min_separation = result.min_separation < 0
                                    ? end.min_separation
                                    : std::min<double>(result.min_separation, end.min_separation);
      }
      if (observer) observer(end, episode);
    }
  }
  result.mean_return = return_sum / static_cast<double>(result.episodes);
  return result;
}

}  // namespace wingman::learner
