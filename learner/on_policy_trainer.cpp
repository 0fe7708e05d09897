#include "learner/on_policy_trainer.h"

#include <stdexcept>

namespace wingman::learner {

struct OnPolicyTrainer::Actor {
  std::unique_ptr<OnPolicyEnv> env;
  std::unique_ptr<OnPolicyActor> actor;
  std::vector<float> running_return;  // [E]
  RolloutSegment segment;
};

// Means of the learner metrics over the updates of one metrics row.
struct OnPolicyTrainer::Window {
  int n = 0;
  double pg = 0, vl = 0, ent = 0, kl = 0, clip = 0, ev = 0, grad = 0, lag = 0, rho = 0;
  void Add(const PolicyLossTerms& t, float ev_, float grad_, double lag_, float rho_) {
    ++n;
    pg += t.policy_loss;
    vl += t.value_loss;
    ent += t.entropy;
    kl += t.approx_kl;
    clip += t.clip_fraction;
    ev += ev_;
    grad += grad_;
    lag += lag_;
    rho += rho_;
  }
};

OnPolicyTrainer::OnPolicyTrainer(const std::string& algo, const A3cOptions& a3c,
                                 const PpoOptions& ppo, const OnPolicyEnvFactory& make_env,
                                 uint64_t seed)
    : algo_(algo), a3c_options_(a3c), ppo_options_(ppo) {
  if (algo != "a2c" && algo != "a3c" && algo != "ppo") {
    throw std::invalid_argument("on-policy trainer: unknown algorithm '" + algo +
                                "' (allowed: a2c, a3c, ppo)");
  }
  const bool is_ppo = algo == "ppo";
  const int actors = algo == "a3c" ? a3c.actors : 1;
  const int envs = is_ppo ? ppo.num_envs : algo == "a2c" ? a3c.actors * a3c.envs_per_actor
                                                          : a3c.envs_per_actor;
  for (int k = 0; k < actors; ++k) {
    auto a = std::make_unique<Actor>();
    a->env = make_env(k, envs, seed + 1000 * (k + 1));
    if (!a->env) throw std::invalid_argument("on-policy trainer: the env factory returned null");
    actors_.push_back(std::move(a));
  }
  const OnPolicyEnv& env0 = *actors_.front()->env;
  spec_ = nn::ActorCriticSpec::From(is_ppo ? ppo.network : a3c.network, env0.obs_dim(),
                                    env0.num_actions());
  if (is_ppo) {
    ppo_ = std::make_unique<PpoLearner>(ppo, spec_, seed);
  } else {
    a3c_ = std::make_unique<A3cLearner>(a3c, spec_, seed);
  }
  for (size_t k = 0; k < actors_.size(); ++k) {
    Actor& a = *actors_[k];
    a.actor = std::make_unique<OnPolicyActor>(spec_, a.env.get(), seed + 7919 * (k + 1),
                                              static_cast<uint32_t>(k));
    a.actor->SetWeights(policy().parameters(), 0);
    a.running_return.assign(a.env->num_envs(), 0.0f);
  }
}

OnPolicyTrainer::~OnPolicyTrainer() = default;

const nn::ActorCritic& OnPolicyTrainer::policy() const {
  return ppo_ ? ppo_->network() : a3c_->network();
}

void OnPolicyTrainer::CountEpisodes(const RolloutSegment& seg, Actor& a) {
  const size_t E = seg.envs;
  for (size_t i = 0; i < seg.rewards.size(); ++i) {
    float& r = a.running_return[i % E];
    r += seg.rewards[i];
    if (seg.terminal[i] || seg.truncated[i]) {
      return_sum_ += r;
      ++returns_counted_;
      ++summary_.episodes;
      r = 0.0f;
    }
  }
  summary_.env_steps += seg.rewards.size();
  ++summary_.segments;
}

namespace {

nlohmann::json Row(const std::string& algo, const OnPolicySummary& s, int n, double pg, double vl,
                   double ent, double kl, double clip, double ev, double grad, double lag) {
  const double inv = n > 0 ? 1.0 / n : 0.0;
  return {{"kind", "learner"},   {"algo", algo},          {"updates", s.updates},
          {"env_steps", s.env_steps}, {"episodes", s.episodes}, {"policy_loss", pg * inv},
          {"value_loss", vl * inv},   {"entropy", ent * inv},  {"approx_kl", kl * inv},
          {"clip_fraction", clip * inv}, {"explained_variance", ev * inv},
          {"grad_norm", grad * inv},  {"lag", lag * inv},      {"stale_segments", s.stale},
          {"rejected_segments", s.rejected}};
}

}  // namespace

void OnPolicyTrainer::Train(uint64_t env_steps, int metrics_every,
                            const std::function<void(const nlohmann::json&)>& on_metrics) {
  const uint64_t until = summary_.env_steps + env_steps;
  if (ppo_) {
    TrainPpo(until, metrics_every, on_metrics);
  } else {
    TrainA3c(until, metrics_every, on_metrics);
  }
}

void OnPolicyTrainer::TrainPpo(uint64_t until, int metrics_every,
                               const std::function<void(const nlohmann::json&)>& on_metrics) {
  Actor& a = *actors_.front();
  Window w;
  while (summary_.env_steps < until) {
    a.actor->Collect(ppo_options_.rollout_steps, &a.segment);
    CountEpisodes(a.segment, a);
    ppo_->Add(a.segment);
    summary_.stale = ppo_->stale();
    summary_.rejected = ppo_->rejected();
    if (!ppo_->Ready()) continue;
    const PpoMetrics m = ppo_->Update();
    ++summary_.updates;
    w.Add(m.loss, m.explained_variance, m.grad_norm, 0.0, 1.0f);
    a.actor->SetWeights(ppo_->network().parameters(), ppo_->version());
    if (on_metrics && metrics_every > 0 && w.n >= metrics_every) {
      nlohmann::json row = Row(algo_, summary_, w.n, w.pg, w.vl, w.ent, w.kl, w.clip, w.ev,
                               w.grad, w.lag);
      row["mean_return"] = returns_counted_ ? return_sum_ / returns_counted_ : 0.0;
      row["epochs_done"] = m.epochs_done;
      on_metrics(row);
      w = Window{};
      return_sum_ = 0;
      returns_counted_ = 0;
    }
  }
}

void OnPolicyTrainer::TrainA3c(uint64_t until, int metrics_every,
                               const std::function<void(const nlohmann::json&)>& on_metrics) {
  Window w;
  while (summary_.env_steps < until) {
    // A round: every actor acts with the weights it holds (synchronised at the round's start),
    // then the segments arrive one by one and each is applied with the learner's newest weights.
    for (auto& a : actors_) {
      a->actor->SetWeights(a3c_->network().parameters(), a3c_->version());
      a->actor->Collect(a3c_options_.rollout_steps, &a->segment);
    }
    for (auto& a : actors_) {
      CountEpisodes(a->segment, *a);
      const A3cMetrics m = a3c_->Update(a->segment);
      summary_.rejected = a3c_->rejected();
      if (!m.accepted) continue;
      ++summary_.updates;
      lag_sum_ += static_cast<double>(m.lag);
      summary_.max_lag = std::max(summary_.max_lag, m.lag);
      summary_.mean_lag = lag_sum_ / static_cast<double>(summary_.updates);
      w.Add(m.loss, m.explained_variance, m.grad_norm, static_cast<double>(m.lag), m.mean_rho);
    }
    if (on_metrics && metrics_every > 0 && w.n >= metrics_every) {
      nlohmann::json row =
          Row(algo_, summary_, w.n, w.pg, w.vl, w.ent, w.kl, w.clip, w.ev, w.grad, w.lag);
      row["mean_return"] = returns_counted_ ? return_sum_ / returns_counted_ : 0.0;
      row["mean_rho"] = w.rho / w.n;
      on_metrics(row);
      w = Window{};
      return_sum_ = 0;
      returns_counted_ = 0;
    }
  }
}

}  // namespace wingman::learner
