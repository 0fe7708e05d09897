#include "learner/ppo.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "learner/advantage.h"

namespace wingman::learner {
namespace {

nn::OptimizerOptions MakeOptimizer(const PpoOptions& o) {
  nn::OptimizerOptions opt;
  opt.kind = "adam";
  opt.learning_rate = static_cast<float>(o.learning_rate);
  opt.eps = static_cast<float>(o.adam_eps);
  return opt;
}

PolicyLossOptions MakeLoss(const PpoOptions& o) {
  PolicyLossOptions l;
  l.objective = PolicyObjective::kClipped;
  l.clip_eps = static_cast<float>(o.clip_eps);
  l.value_coef = static_cast<float>(o.value_coef);
  l.entropy_coef = static_cast<float>(o.entropy_coef);
  return l;
}

template <class M>
void Resize(M& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) m.resize(rows, cols);
}

}  // namespace

PpoLearner::PpoLearner(const PpoOptions& options, const nn::ActorCriticSpec& spec, uint64_t seed)
    : options_(options),
      net_(spec),
      optimizer_(spec.ParameterCount(), MakeOptimizer(options)),
      loss_(MakeLoss(options)),
      rng_(seed ^ 0x9E3779B97F4A7C15ull) {
  net_.Initialize(nn::ParseInit(options.network.init), seed);
}

bool PpoLearner::Add(const RolloutSegment& seg) {
  if (seg.policy_version != version_) {
    ++stale_;
    if (version_ > seg.policy_version) {
      max_stale_lag_ = std::max(max_stale_lag_, version_ - seg.policy_version);
    }
    return false;
  }
  if (!CheckSegment(seg, net_.spec()).empty() ||
      (!queue_.empty() && seg.steps != queue_.front().steps)) {
    ++rejected_;
    return false;
  }
  queue_.push_back(seg);
  return true;
}

void PpoLearner::BuildBatch() {
  const int T = static_cast<int>(queue_.front().steps), D = net_.spec().obs_dim;
  const int S = net_.state_dim();
  int Q = 0;
  for (const auto& s : queue_) Q += static_cast<int>(s.envs);
  steps_ = T;
  sequences_ = Q;
  const size_t n = static_cast<size_t>(Q) * T;
  Resize(obs_, D, static_cast<Eigen::Index>(n));
  Resize(state0_, S, Q);
  reset_.assign(n, 0);
  actions_.resize(n);
  old_logp_.resize(n);
  advantages_.resize(n);
  returns_.resize(n);
  old_values_.resize(n);
  SegmentInputs in;
  std::vector<float> ret, adv;
  int q0 = 0;
  for (const auto& seg : queue_) {
    const int E = static_cast<int>(seg.envs);
    const size_t m = static_cast<size_t>(T) * E;
    MakeSegmentInputs(seg, S, &in);
    std::vector<float> bootstrap(E);
    if (S > 0) {  // the state at s_T needs the whole segment
      net_.Forward(in.obs, T + 1, in.reset.data(), in.state0);
      std::copy_n(net_.values().data() + m, E, bootstrap.begin());
    } else {
      net_.Forward(in.obs.rightCols(E), 1, nullptr, in.state0);
      std::copy_n(net_.values().data(), E, bootstrap.begin());
    }
    std::vector<float> rewards(seg.rewards);
    for (float& r : rewards) r *= static_cast<float>(options_.reward_scale);
    SegmentView view{T, E, rewards, seg.values, bootstrap, seg.terminal, seg.truncated, {}};
    ret.resize(m);
    adv.resize(m);
    Gae(view, static_cast<float>(options_.gamma), static_cast<float>(options_.gae_lambda), ret,
        adv);
    for (int e = 0; e < E; ++e) {
      for (int t = 0; t < T; ++t) {
        const size_t g = static_cast<size_t>(q0 + e) * T + t, i = static_cast<size_t>(t) * E + e;
        obs_.col(static_cast<Eigen::Index>(g)) = in.obs.col(static_cast<Eigen::Index>(i));
        reset_[g] = in.reset[i];
        actions_[g] = seg.actions[i];
        old_logp_[g] = seg.behaviour_logp[i];
        advantages_[g] = adv[i];
        returns_[g] = ret[i];
        old_values_[g] = seg.values[i];
      }
      if (S > 0) state0_.col(q0 + e) = in.state0.col(e);
    }
    q0 += E;
  }
}

float PpoLearner::MinibatchStep(std::span<const int> units, PolicyLossTerms* terms) {
  const bool recurrent = net_.state_dim() > 0;
  const int B = static_cast<int>(units.size()), steps = recurrent ? steps_ : 1;
  const Eigen::Index M = static_cast<Eigen::Index>(B) * steps;
  Resize(mb_obs_, obs_.rows(), M);
  Resize(mb_state0_, net_.state_dim(), B);
  mb_reset_.resize(M);
  mb_actions_.resize(M);
  mb_logp_.resize(M);
  mb_adv_.resize(M);
  mb_ret_.resize(M);
  for (int t = 0; t < steps; ++t) {
    for (int j = 0; j < B; ++j) {
      const size_t g = recurrent ? static_cast<size_t>(units[j]) * steps_ + t : units[j];
      const Eigen::Index c = static_cast<Eigen::Index>(t) * B + j;  // time-major   [T, B]
      mb_obs_.col(c) = obs_.col(static_cast<Eigen::Index>(g));
      mb_reset_[c] = reset_[g];
      mb_actions_[c] = actions_[g];
      mb_logp_[c] = old_logp_[g];
      mb_adv_[c] = advantages_[g];
      mb_ret_[c] = returns_[g];
    }
  }
  if (recurrent) {
    for (int j = 0; j < B; ++j) mb_state0_.col(j) = state0_.col(units[j]);
  }
  if (options_.normalize_advantages && M > 1) {
    const Eigen::Map<Eigen::ArrayXf> a(mb_adv_.data(), M);
    const float mean = a.mean();
    const float sd = std::sqrt((a - mean).square().sum() / static_cast<float>(M - 1));
    Eigen::Map<Eigen::ArrayXf>(mb_adv_.data(), M) = (a - mean) / (sd + 1e-8f);
  }
  net_.Forward(mb_obs_, steps, recurrent ? mb_reset_.data() : nullptr, mb_state0_);
  Resize(dlogits_, net_.spec().num_actions, M);
  Resize(dvalues_, M, 1);
  *terms =
      loss_.Compute(net_.logits(), net_.values(),
                    PolicyLossBatch{mb_actions_, mb_logp_, mb_adv_, mb_ret_}, dlogits_, dvalues_);
  net_.Backward(dlogits_, dvalues_);
  const float norm = nn::ClipGradNorm(net_.gradients(), static_cast<float>(options_.max_grad_norm));
  if (std::isfinite(norm) && std::isfinite(terms->total)) {
    optimizer_.Step(net_.parameters(), net_.gradients());
  }
  return norm;
}

PpoMetrics PpoLearner::Update() {
  PpoMetrics m;
  if (queue_.empty()) return m;
  // The batch in worker order, not arrival order: over DDS the workers' segments of one version
  // arrive in any order, and the mini-batches (a seeded shuffle of batch positions) would differ.
  std::stable_sort(queue_.begin(), queue_.end(),
                   [](const RolloutSegment& a, const RolloutSegment& b) { return a.worker_id < b.worker_id; });
  BuildBatch();
  queue_.clear();
  m.samples = static_cast<uint64_t>(sequences_) * steps_;
  m.explained_variance = ExplainedVariance(old_values_, returns_);
  const bool recurrent = net_.state_dim() > 0;
  const int units = recurrent ? sequences_ : sequences_ * steps_;
  const int count = std::min(options_.minibatches, units);
  std::vector<int> order(units);
  std::iota(order.begin(), order.end(), 0);
  double pg = 0, vl = 0, ent = 0, clip = 0, grad = 0;
  for (int epoch = 0; epoch < options_.epochs && !m.early_stopped; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng_);
    for (int k = 0; k < count; ++k) {
      const int lo = k * units / count, hi = (k + 1) * units / count;
      PolicyLossTerms t;
      grad += MinibatchStep(std::span<const int>(order).subspan(lo, hi - lo), &t);
      pg += t.policy_loss;
      vl += t.value_loss;
      ent += t.entropy;
      clip += t.clip_fraction;
      m.loss.approx_kl = t.approx_kl;
      ++m.minibatch_steps;
      if (options_.target_kl > 0 && t.approx_kl > options_.target_kl) {
        m.early_stopped = true;
        break;
      }
    }
    ++m.epochs_done;
  }
  const double inv = 1.0 / m.minibatch_steps;
  m.loss.policy_loss = static_cast<float>(pg * inv);
  m.loss.value_loss = static_cast<float>(vl * inv);
  m.loss.entropy = static_cast<float>(ent * inv);
  m.loss.clip_fraction = static_cast<float>(clip * inv);
  m.loss.total = m.loss.policy_loss + loss_.options().value_coef * m.loss.value_loss -
                 loss_.options().entropy_coef * m.loss.entropy;
  m.grad_norm = static_cast<float>(grad * inv);
  m.updated = true;
  ++version_;
  return m;
}

void PpoLearner::SetProgress(double done) {
  if (!options_.anneal_lr) return;
  const double left = std::clamp(1.0 - done, 1e-3, 1.0);
  optimizer_.set_learning_rate(static_cast<float>(options_.learning_rate * left));
}

}  // namespace wingman::learner
