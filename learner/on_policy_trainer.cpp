#include "learner/on_policy_trainer.h"

#include "common/run_record.h"
#include "learner/on_policy_metrics.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <vector>

namespace wingman::learner {
namespace {

using Clock = std::chrono::steady_clock;

struct Actor {
  std::unique_ptr<VecEnv> env;
  std::unique_ptr<OnPolicyActor> actor;
  RolloutSegment segment;
};

// Progress, episodes, checkpoints and evaluations: what both loops share.
class Bookkeeping {
 public:
  Bookkeeping(const OnPolicyConfig& config, const OnPolicyHooks& hooks, VecEnv* eval_env,
              OnPolicyResult* result)
      : config_(config),
        hooks_(hooks),
        eval_env_(eval_env),
        r_(*result),
        start_(Clock::now()),
        last_progress_(start_) {
    next_checkpoint_ = config.train.checkpoint_every > 0 ? config.train.checkpoint_every : -1;
    next_eval_ = config.train.eval_every > 0 ? config.train.eval_every : -1;
  }
  bool Done() const { return r_.progress.env_steps >= config_.train.budget; }
  // The share of the budget done (the learning-rate schedules).
  double Fraction() const {
    return static_cast<double>(r_.progress.env_steps) / static_cast<double>(config_.train.budget);
  }
  void Segment(const RolloutSegment& seg, std::vector<EpisodeEnd>* ended) {
    r_.progress.env_steps += static_cast<int64_t>(seg.rewards.size());
    ++r_.segments;
    for (const EpisodeEnd& end : *ended) {
      ++r_.progress.episodes;
      r_.outcomes.Add(end.outcome);
      recent_.Add(end.success);
    }
    ended->clear();
  }
  void Metrics(OnPolicyMetricsWindow* w, const std::string& algo, nlohmann::json extra) {
    if (!hooks_.metrics || w->updates() == 0) return;
    Refresh();
    const TrainProgress& p = r_.progress;
    std::vector<std::pair<std::string, double>> train = w->Means(/*clip_fraction=*/true);
    train.insert(train.end(), {{"stale_segments", static_cast<double>(r_.stale_segments)},
                               {"rejected_segments", static_cast<double>(r_.rejected_segments)}});
    nlohmann::json row = LearnerRecord(
        {p.wall_s, p.env_steps, p.updates, p.episodes, p.steps_per_s, p.updates_per_s, p.success_rate},
        train);
    row["algo"] = algo;
    row["train"].update(extra);
    hooks_.metrics(row);
    w->Clear();
  }
  // Checkpoints, evaluations and progress lines that are due.
  void Due(const nn::ActorCritic& policy) {
    const int64_t steps = r_.progress.env_steps;
    if (next_checkpoint_ > 0 && steps >= next_checkpoint_) {
      next_checkpoint_ += config_.train.checkpoint_every;
      Refresh();
      if (hooks_.checkpoint) hooks_.checkpoint(policy, r_.progress);
    }
    if (next_eval_ > 0 && steps >= next_eval_ && eval_env_ != nullptr) {
      next_eval_ += config_.train.eval_every;
      GreedyActorCriticPolicy greedy(policy, eval_env_->num_envs());
      const EvalResult e = Evaluate(greedy, *eval_env_, config_.eval.episodes);
      Refresh();
      if (hooks_.evaluated) hooks_.evaluated(e, r_.progress);
    }
    const double since = std::chrono::duration<double>(Clock::now() - last_progress_).count();
    if (hooks_.progress && since >= config_.train.progress_every_s) {
      last_progress_ = Clock::now();
      Refresh();
      hooks_.progress(r_.progress);
    }
  }
  void Refresh() {
    TrainProgress& p = r_.progress;
    p.wall_s = std::chrono::duration<double>(Clock::now() - start_).count();
    p.steps_per_s = p.wall_s > 0 ? p.env_steps / p.wall_s : 0;
    p.updates_per_s = p.wall_s > 0 ? p.updates / p.wall_s : 0;
    p.epsilon = 0;
    p.success_rate = recent_.rate();
  }

 private:
  const OnPolicyConfig& config_;
  const OnPolicyHooks& hooks_;
  VecEnv* eval_env_;
  OnPolicyResult& r_;
  Clock::time_point start_, last_progress_;
  int64_t next_checkpoint_, next_eval_;
  RecentSuccess recent_;  // the last 100 training episodes
};

void TrainPpo(const OnPolicyConfig& config, Actor& a, const nn::ActorCriticSpec& spec,
              uint64_t seed, Bookkeeping& book, OnPolicyResult* r) {
  PpoLearner learner(config.ppo, spec, seed);
  a.actor->SetWeights(learner.network().parameters(), learner.version());
  std::vector<EpisodeEnd> ended;
  OnPolicyMetricsWindow w;
  PpoMetrics last;
  while (!book.Done()) {
    a.actor->Collect(config.ppo.rollout_steps, &a.segment, &ended);
    book.Segment(a.segment, &ended);
    learner.Add(a.segment);
    r->stale_segments = learner.stale();
    r->rejected_segments = learner.rejected();
    if (learner.Ready()) {
      learner.SetProgress(book.Fraction());
      last = learner.Update();
      ++r->progress.updates;
      w.Add(last);
      a.actor->SetWeights(learner.network().parameters(), learner.version());
      if (w.updates() >= config.ppo.metrics_every) {
        book.Metrics(&w, "ppo",
                     {{"epochs_done", last.epochs_done},
                      {"early_stopped", last.early_stopped},
                      {"max_stale_lag", learner.max_stale_lag()}});
      }
    }
    book.Due(learner.network());
  }
  book.Metrics(&w, "ppo", {{"epochs_done", last.epochs_done}});
  r->policy = std::make_unique<nn::ActorCritic>(learner.network());
}

void TrainA3c(const OnPolicyConfig& config, std::vector<Actor>& actors,
              const nn::ActorCriticSpec& spec, uint64_t seed, Bookkeeping& book,
              OnPolicyResult* r) {
  A3cLearner learner(config.a3c, spec, seed);
  std::vector<EpisodeEnd> ended;
  OnPolicyMetricsWindow w;
  double lag_sum = 0;
  uint64_t applied = 0;
  while (!book.Done()) {
    // A round: every actor acts with the weights of the round's start; then the segments
    // arrive one by one and each is applied at once with the learner's newest weights.
    for (Actor& a : actors) {
      a.actor->SetWeights(learner.network().parameters(), learner.version());
      a.actor->Collect(config.a3c.rollout_steps, &a.segment, &ended);
    }
    for (Actor& a : actors) {
      book.Segment(a.segment, &ended);
      learner.SetProgress(book.Fraction());
      const A3cMetrics m = learner.Update(a.segment);
      r->rejected_segments = learner.rejected();
      if (!m.accepted) continue;
      ++r->progress.updates;
      ++applied;
      lag_sum += static_cast<double>(m.lag);
      r->max_lag = std::max(r->max_lag, m.lag);
      w.Add(m);
    }
    r->mean_lag = applied ? lag_sum / static_cast<double>(applied) : 0.0;
    if (w.updates() >= config.a3c.metrics_every) {
      book.Metrics(&w, config.algo, {{"mean_rho", w.mean_rho()}});
    }
    book.Due(learner.network());
  }
  if (w.updates() > 0) book.Metrics(&w, config.algo, {{"mean_rho", w.mean_rho()}});
  r->policy = std::make_unique<nn::ActorCritic>(learner.network());
}

}  // namespace

nn::ActorCriticSpec OnPolicySpec(const OnPolicyConfig& config, int obs_dim, int num_actions) {
  return nn::ActorCriticSpec::From(config.algo == "ppo" ? config.ppo.network : config.a3c.network,
                                   obs_dim, num_actions);
}

OnPolicyResult TrainOnPolicy(const OnPolicyConfig& config, const VecEnvFactory& make_env,
                             VecEnv* eval_env, uint64_t seed, const OnPolicyHooks& hooks) {
  const std::string& algo = config.algo;
  if (algo != "a2c" && algo != "a3c" && algo != "ppo") {
    throw std::invalid_argument("on-policy training: unknown algorithm '" + algo +
                                "' (allowed: a2c, a3c, ppo)");
  }
  const int actors = algo == "a3c" ? config.a3c.actors : 1;
  if (config.train.envs % actors != 0) {
    throw std::invalid_argument("a3c: train.envs must be a multiple of a3c.actors, got envs = " +
                                std::to_string(config.train.envs) +
                                ", actors = " + std::to_string(actors));
  }
  std::vector<Actor> pool(actors);
  for (int k = 0; k < actors; ++k) {
    pool[k].env = make_env(k, config.train.envs / actors, seed + 1000 * (k + 1));
    if (!pool[k].env) throw std::invalid_argument("on-policy training: no environment");
  }
  const nn::ActorCriticSpec spec =
      OnPolicySpec(config, pool[0].env->obs_dim(), pool[0].env->num_actions());
  for (int k = 0; k < actors; ++k) {
    pool[k].actor =
        std::make_unique<OnPolicyActor>(spec, pool[k].env.get(), seed + 7919 * (k + 1), k);
  }
  OnPolicyResult result;
  result.outcomes = OutcomeTally(pool[0].env->outcome_names());
  Bookkeeping book(config, hooks, eval_env, &result);
  if (algo == "ppo") {
    TrainPpo(config, pool[0], spec, seed, book, &result);
  } else {
    TrainA3c(config, pool, spec, seed, book, &result);
  }
  book.Refresh();
  return result;
}

}  // namespace wingman::learner
