#include "learner/trainer.h"

#include "common/run_record.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>

namespace wingman::learner {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

nlohmann::json MetricsJson(const MetricsWindow& window, const TrainProgress& p, int64_t rejected) {
  const UpdateMetrics m = window.Mean();
  return LearnerRecord({p.wall_s, p.env_steps, p.updates, p.episodes, p.steps_per_s, p.updates_per_s,
                        p.success_rate},
                       {{"loss", m.loss},
                        {"q_taken", m.q_taken},
                        {"target", m.target},
                        {"td_abs", m.td_abs},
                        {"grad_norm", m.grad_norm},
                        {"epsilon", p.epsilon},
                        {"rejected_batches", static_cast<double>(rejected)}});
}

}  // namespace

void RecentSuccess::Add(bool success) {
  recent_.push_back(success);
  successes_ += success;
  if (recent_.size() > window_) {
    successes_ -= recent_.front();
    recent_.pop_front();
  }
}

TrainResult Train(const DqnTrainConfig& config, VecEnv& env, VecEnv* eval_env, uint64_t seed,
                  const TrainHooks& hooks) {
  const TrainOptions& opt = config.train;
  const int E = env.num_envs(), obs_dim = env.obs_dim();
  const nn::NetworkSpec spec = nn::NetworkSpec::From(config.network, obs_dim, env.num_actions());
  TrainResult result;
  result.outcomes = OutcomeTally(env.outcome_names());
  result.learner = MakeQLearner(opt.algo, config.dqn, spec, nn::ParseInit(config.network.init), seed + 1);
  QLearner& learner = *result.learner;
  ReplayBuffer replay(obs_dim, config.replay);
  result.replay_memory_bytes = replay.memory_bytes();
  NStepAccumulator nstep(E, config.replay.n_step, config.dqn.gamma, obs_dim);
  EpsilonGreedyAgent agent(learner.online().spec(), seed + 2);
  agent.SetParameters(learner.online().parameters(), 0);
  std::mt19937_64 sample_rng(seed + 3);

  const auto& ex = config.exploration;
  EpisodeDecayEpsilon decay(ex.epsilon_start, ex.epsilon_decay, ex.epsilon_min);
  const bool apex = ex.schedule == "apex";
  std::vector<float> epsilon(E);
  for (int e = 0; e < E; ++e) {
    epsilon[e] = apex ? static_cast<float>(ApexEpsilon(e, E, ex.apex_base, ex.apex_alpha))
                      : static_cast<float>(decay.value());
  }

  std::vector<int32_t> actions(E);
  nn::AlignedFloats obs(static_cast<size_t>(E) * obs_dim);  // s_t, kept across the step
  std::vector<EpisodeEnd> ended;
  RecentSuccess recent;
  MetricsWindow window;
  Batch batch;
  double credit = 0;
  TrainProgress& p = result.progress;
  const auto start = Clock::now();
  auto last_progress = start;
  int64_t next_checkpoint = opt.checkpoint_every > 0 ? opt.checkpoint_every : -1;
  int64_t next_eval = opt.eval_every > 0 ? opt.eval_every : -1;
  const int64_t warmup = std::max<int64_t>(opt.learning_starts, config.dqn.batch_size);
  auto refresh = [&] {
    p.wall_s = Seconds(start);
    p.steps_per_s = p.wall_s > 0 ? p.env_steps / p.wall_s : 0;
    p.updates_per_s = p.wall_s > 0 ? p.updates / p.wall_s : 0;
    p.epsilon = apex ? epsilon[0] : decay.value();
    p.success_rate = recent.rate();
  };

  env.Reset();
  while (p.env_steps < opt.budget) {
    // Act: one batched forward pass for all E environments.   obs: [obs_dim, E]
    std::copy(env.obs(), env.obs() + obs.size(), obs.begin());
    agent.Act(Eigen::Map<const Eigen::MatrixXf>(obs.data(), obs_dim, E), epsilon, actions);
    env.Guide(ex.demo_fraction, actions);
    env.Step(actions);
    p.env_steps += E;

    // Observe: transitions into the replay (through the n-step accumulator; n = 1 passes through).
    for (int e = 0; e < E; ++e) {
      nstep.Push(e, {obs.data() + static_cast<size_t>(e) * obs_dim, static_cast<size_t>(obs_dim)},
                 actions[e], env.reward()[e], {env.next_obs(e), static_cast<size_t>(obs_dim)},
                 env.terminal()[e] != 0, env.truncated()[e] != 0, &replay);
    }
    ended.clear();
    env.TakeEnded(&ended);
    for (const EpisodeEnd& end : ended) {
      ++p.episodes;
      result.outcomes.Add(end.outcome);
      recent.Add(end.success);
      if (!apex) decay.OnEpisodeEnd();  // eq. 6.8, once per finished episode
    }
    if (!apex) std::fill(epsilon.begin(), epsilon.end(), static_cast<float>(decay.value()));

    // Update: replay_ratio gradient steps per environment step.
    if (replay.size() >= warmup) {
      credit += E * opt.replay_ratio;
      const double progress = std::min(1.0, double(p.env_steps) / double(opt.budget));
      const double beta = config.replay.beta0 + (1.0 - config.replay.beta0) * progress;
      while (credit >= 1.0) {
        credit -= 1.0;
        replay.Sample(config.dqn.batch_size, beta, sample_rng, &batch);
        const UpdateMetrics m = learner.Update(batch);
        window.Add(m);
        if (!m.accepted) continue;
        ++p.updates;
        if (replay.prioritized()) replay.UpdatePriorities(batch.indices, learner.td_abs());
        if (p.updates % opt.sync_every == 0) {
          agent.SetParameters(learner.online().parameters(), p.updates);
        }
        if (p.updates % opt.metrics_every == 0) {
          refresh();
          if (hooks.metrics) hooks.metrics(MetricsJson(window, p, learner.rejected_batches()));
          window.Clear();
        }
      }
    }

    if (next_checkpoint > 0 && p.env_steps >= next_checkpoint) {
      next_checkpoint += opt.checkpoint_every;
      refresh();
      if (hooks.checkpoint) hooks.checkpoint(learner, p);
    }
    if (next_eval > 0 && p.env_steps >= next_eval && eval_env) {
      next_eval += opt.eval_every;
      GreedyQPolicy greedy(learner.online());
      const EvalResult r = Evaluate(greedy, *eval_env, config.eval.episodes);
      refresh();
      if (hooks.evaluated) hooks.evaluated(r, p);
    }
    if (hooks.progress && Seconds(last_progress) >= opt.progress_every_s) {
      last_progress = Clock::now();
      refresh();
      hooks.progress(p);
    }
  }
  refresh();
  result.replay_rejected = replay.rejected();
  return result;
}

}  // namespace wingman::learner
