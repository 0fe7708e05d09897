#include "worker/env_batch.h"

#include "worker/oracle.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace wingman::worker {

EnvBatch::EnvBatch(std::shared_ptr<const EnvScenarios> scenarios, int num_envs, uint64_t seed,
                   ScenarioOrder order)
    : demo_rng_(seed ^ 0xD1B54A32D192ED03ull) {
  if (!scenarios) throw std::invalid_argument("EnvBatch: no scenario set given");
  if (num_envs < 1) {
    throw std::invalid_argument("EnvBatch: num_envs must be >= 1, got " + std::to_string(num_envs));
  }
  envs_.reserve(num_envs);
  for (int e = 0; e < num_envs; ++e) {
    envs_.emplace_back(scenarios, seed, e);
    if (order == ScenarioOrder::kCycle) envs_.back().SetScenarioCycle(e, num_envs);
  }
  obs_dim_ = scenarios->obs_dim();
  obs_.assign(static_cast<size_t>(num_envs) * obs_dim_, 0.0f);
  final_obs_.assign(obs_.size(), 0.0f);
  reward_.assign(num_envs, 0.0f);
  terminal_.assign(num_envs, 0);
  truncated_.assign(num_envs, 0);
}

EnvBatch::EnvBatch(std::shared_ptr<ScenarioFeed> feed, int num_envs, uint64_t seed,
                   ScenarioOrder order)
    : EnvBatch(feed ? feed->Window(0) : nullptr, num_envs, seed, order) {
  feed_ = std::move(feed);
  if (feed_->streaming()) next_refresh_ = static_cast<uint64_t>(feed_->refresh_steps());
}

void EnvBatch::Refresh() {
  next_refresh_ += static_cast<uint64_t>(feed_->refresh_steps());
  std::shared_ptr<const EnvScenarios> set;
  if (feed_->wait()) {
    set = feed_->Window(++window_);
  } else {
    set = feed_->Newest(window_ + 1, &window_);
    if (!set) return;  // keep flying the current window
  }
  for (UavEnv& env : envs_) env.SetScenarios(set);
}

void EnvBatch::Reset() {
  for (int e = 0; e < num_envs(); ++e)
    envs_[e].Reset(obs_.data() + static_cast<size_t>(e) * obs_dim_);
  std::fill(reward_.begin(), reward_.end(), 0.0f);
  std::fill(terminal_.begin(), terminal_.end(), 0);
  std::fill(truncated_.begin(), truncated_.end(), 0);
}

void EnvBatch::Step(std::span<const int32_t> actions) {
  const int n = num_envs();
  if (static_cast<int>(actions.size()) != n) {
    throw std::invalid_argument("EnvBatch::Step: got " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(n) + " environments");
  }
  for (int e = 0; e < n; ++e) {
    float* row = obs_.data() + static_cast<size_t>(e) * obs_dim_;
    const StepResult r = envs_[e].Step(actions[e], row);
    reward_[e] = r.reward;
    terminal_[e] = IsTerminal(r.outcome);
    truncated_[e] = r.outcome == Outcome::kTimeout;
    if (r.outcome != Outcome::kNone) {
      std::copy(row, row + obs_dim_, final_obs_.data() + static_cast<size_t>(e) * obs_dim_);
      counts_.Add(r.outcome);
      finished_.push_back(envs_[e].TakeLastEpisode());
      finished_.back().env = e;
      envs_[e].Reset(row);
    }
  }
  env_steps_ += n;
  if (next_refresh_ > 0 && env_steps_ >= next_refresh_) Refresh();
}

void EnvBatch::Guide(double fraction, std::span<int32_t> actions) {
  const int n = num_envs();
  if (static_cast<int>(actions.size()) != n) {
    throw std::invalid_argument("EnvBatch::Guide: got " + std::to_string(actions.size()) +
                                " actions for " + std::to_string(n) + " environments");
  }
  if (fraction <= 0.0) return;
  demos_.resize(static_cast<size_t>(n));
  for (int e = 0; e < n; ++e) {
    Demonstration& d = demos_[static_cast<size_t>(e)];
    const UavEnv& env = envs_[e];
    const int t = env.step();
    // Guide runs once before every Step, so step 0 is seen once per episode.
    if (t == 0) {
      d.active = demo_rng_.Bernoulli(fraction);
      if (d.active) {
        // The avoidability check's grid and beam: about 7 ms per episode on the test sets.
        OracleSummary o = SolveEpisode(env, kAvoidableCheck);
        d.active = o.solved;
        d.actions = std::move(o.actions);
        ++(o.solved ? guided_episodes_ : unguided_episodes_);
      }
    }
    if (d.active && static_cast<size_t>(t) < d.actions.size()) actions[e] = d.actions[t];
  }
}

namespace {

std::vector<float> Flat(const planner::Path& path) {  // [n, 3]
  std::vector<float> out;
  out.reserve(3 * path.size());
  for (const auto& p : path) out.insert(out.end(), {float(p.x()), float(p.y()), float(p.z())});
  return out;
}

}  // namespace

void EnvBatch::TakeEnded(std::vector<EpisodeEnd>* out) {
  for (EpisodeRecord& r : finished_) {
    EpisodeEnd end;
    end.env = r.env;
    end.outcome = static_cast<int>(r.outcome);
    end.success = r.outcome == Outcome::kGoal;
    end.episode_return = r.episode_return;
    end.length = r.length;
    end.min_separation = r.min_separation;
    end.scenario = planner::ToString(r.place);
    end.path = std::move(r.path);
    if (r.source) {
      end.planned_path = Flat(r.source->slave_path);
      if (!r.source->masters.empty()) end.master_path = Flat(r.source->masters.front().path);
    }
    out->push_back(std::move(end));
  }
  finished_.clear();
}

std::vector<EpisodeRecord> EnvBatch::TakeFinished() {
  std::vector<EpisodeRecord> out;
  out.swap(finished_);
  return out;
}

}  // namespace wingman::worker
