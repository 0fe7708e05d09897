#include "learner/rollout.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wingman::learner {

OnPolicyActor::OnPolicyActor(const nn::ActorCriticSpec& spec, VecEnv* env, uint64_t seed,
                             uint32_t worker_id)
    : net_(spec), env_(env), rng_(seed), worker_id_(worker_id) {
  if (env == nullptr) throw std::invalid_argument("on-policy actor: no environment");
  if (env->obs_dim() != spec.obs_dim || env->num_actions() != spec.num_actions) {
    throw std::invalid_argument(
        "on-policy actor: the environment has obs_dim " + std::to_string(env->obs_dim()) + " and " +
        std::to_string(env->num_actions()) + " actions, the network " + spec.ToString());
  }
  state_ = nn::MatrixXf::Zero(spec.state_dim(), env->num_envs());
  actions_.resize(env->num_envs());
}

void OnPolicyActor::SetWeights(std::span<const float> params, uint64_t version) {
  net_.SetParameters(params);
  version_ = version;
}

void OnPolicyActor::Collect(int steps, RolloutSegment* seg, std::vector<EpisodeEnd>* ended) {
  if (steps < 1)
    throw std::invalid_argument("rollout steps must be >= 1, got " + std::to_string(steps));
  const int E = env_->num_envs(), D = env_->obs_dim();
  if (!started_) {
    env_->Reset();
    state_.setZero();
    started_ = true;
  }
  const size_t n = static_cast<size_t>(steps) * E;
  seg->worker_id = worker_id_;
  seg->sequence = sequence_++;
  seg->policy_version = version_;
  seg->obs_dim = D;
  seg->steps = steps;
  seg->envs = E;
  seg->obs.resize(n * D);
  seg->actions.resize(n);
  seg->actions_cont.clear();
  seg->rewards.resize(n);
  seg->terminal.resize(n);
  seg->truncated.resize(n);
  seg->behaviour_logp.resize(n);
  seg->values.resize(n);
  seg->initial_state.assign(state_.data(),
                            state_.data() + state_.size());  // [E, S] = [S, E] col-major
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  for (int t = 0; t < steps; ++t) {
    const size_t at = static_cast<size_t>(t) * E;
    const Eigen::Map<const nn::MatrixXf> obs(env_->obs(), D, E);  // [obs_dim, E]
    std::copy_n(env_->obs(), static_cast<size_t>(E) * D, seg->obs.begin() + at * D);
    net_.Forward(obs, 1, nullptr, state_);
    for (int e = 0; e < E; ++e) {
      float logp = 0.0f;
      actions_[e] = nn::SampleCategorical(net_.logits().col(e), uniform(rng_), &logp);
      seg->actions[at + e] = actions_[e];
      seg->behaviour_logp[at + e] = logp;
      seg->values[at + e] = net_.values()[e];
    }
    state_ = net_.final_state();
    env_->Step(actions_);
    if (ended != nullptr) env_->TakeEnded(ended);
    for (int e = 0; e < E; ++e) {
      seg->rewards[at + e] = env_->reward()[e];
      seg->terminal[at + e] = env_->terminal()[e];
      seg->truncated[at + e] = env_->truncated()[e];
      if (state_.rows() > 0 && (env_->terminal()[e] || env_->truncated()[e]))
        state_.col(e).setZero();
    }
  }
  seg->bootstrap_obs.assign(env_->obs(), env_->obs() + static_cast<size_t>(E) * D);
}

std::string CheckSegment(const RolloutSegment& s, const nn::ActorCriticSpec& spec) {
  if (s.steps < 1 || s.envs < 1) return "segment has no steps or no environments";
  if (static_cast<int>(s.obs_dim) != spec.obs_dim) {
    return "segment obs_dim " + std::to_string(s.obs_dim) + ", the network expects " +
           std::to_string(spec.obs_dim);
  }
  const size_t n = static_cast<size_t>(s.steps) * s.envs, D = s.obs_dim;
  const size_t S = static_cast<size_t>(spec.state_dim());
  if (s.obs.size() != n * D || s.actions.size() != n || s.rewards.size() != n ||
      s.terminal.size() != n || s.truncated.size() != n || s.behaviour_logp.size() != n ||
      s.values.size() != n || s.bootstrap_obs.size() != s.envs * D ||
      s.initial_state.size() != s.envs * S) {
    return "segment arrays do not match T = " + std::to_string(s.steps) +
           ", E = " + std::to_string(s.envs) + ", obs_dim = " + std::to_string(D) +
           ", state_dim = " + std::to_string(S);
  }
  auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!finite(s.obs) || !finite(s.rewards) || !finite(s.behaviour_logp) ||
      !finite(s.bootstrap_obs) || !finite(s.initial_state)) {
    return "segment holds a non-finite value";
  }
  for (int32_t a : s.actions) {
    if (a < 0 || a >= spec.num_actions) {
      return "segment action " + std::to_string(a) + " outside [0, " +
             std::to_string(spec.num_actions) + ")";
    }
  }
  return "";
}

void MakeSegmentInputs(const RolloutSegment& s, int state_dim, SegmentInputs* in) {
  const int T = static_cast<int>(s.steps), E = static_cast<int>(s.envs),
            D = static_cast<int>(s.obs_dim);
  in->steps = T;
  in->envs = E;
  in->obs.resize(D, static_cast<Eigen::Index>(T + 1) * E);
  std::copy(s.obs.begin(), s.obs.end(), in->obs.data());
  std::copy(s.bootstrap_obs.begin(), s.bootstrap_obs.end(),
            in->obs.data() + static_cast<size_t>(T) * E * D);
  in->reset.assign(static_cast<size_t>(T + 1) * E, 0);
  for (size_t i = 0; i < static_cast<size_t>(T) * E; ++i) {
    in->reset[i + E] = s.terminal[i] | s.truncated[i];
  }
  in->state0 = Eigen::Map<const nn::MatrixXf>(s.initial_state.data(), state_dim, E);
}

void LogProbOfActions(const nn::ConstMatRef& logits, std::span<const int32_t> actions,
                      std::span<float> out) {
  for (size_t j = 0; j < actions.size(); ++j) {
    const auto z = logits.col(static_cast<Eigen::Index>(j));
    const float m = z.maxCoeff();
    out[j] = z[actions[j]] - m - std::log((z.array() - m).exp().sum());
  }
}

}  // namespace wingman::learner
