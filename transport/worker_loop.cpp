#include "transport/worker_loop.h"

#include "transport/actor_reports.h"

#include "learner/replay.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

namespace wingman::transport {

namespace {

// Accumulates transitions of E envs into one TransitionBatch until it holds batch_transitions.
class BatchBuilder {
 public:
  BatchBuilder(const WorkerLoopOptions& o, int obs_dim) : o_(o), obs_dim_(obs_dim) { Clear(); }
  void Add(const float* obs, const float* next_obs, int32_t action, float reward, uint8_t terminal,
           uint8_t truncated, int steps = 0) {
    if (steps > 0) b_.steps.push_back(static_cast<uint8_t>(steps));
    b_.obs.insert(b_.obs.end(), obs, obs + obs_dim_);
    b_.next_obs.insert(b_.next_obs.end(), next_obs, next_obs + obs_dim_);
    b_.actions.push_back(action);
    b_.rewards.push_back(reward);
    b_.terminal.push_back(terminal);
    b_.truncated.push_back(truncated);
    ++b_.count;
  }
  bool full() const { return b_.count >= o_.batch_transitions; }
  bool empty() const { return b_.count == 0; }
  TransitionBatch& batch() { return b_; }
  void Clear() {
    b_.run_id = o_.run_id;
    b_.worker_id = o_.worker_id;
    b_.incarnation = o_.incarnation;
    b_.obs_dim = static_cast<uint32_t>(obs_dim_);
    b_.count = 0;
    b_.obs.clear();
    b_.next_obs.clear();
    b_.actions.clear();
    b_.rewards.clear();
    b_.terminal.clear();
    b_.truncated.clear();
    b_.steps.clear();
  }

 private:
  const WorkerLoopOptions& o_;
  const int obs_dim_;
  TransitionBatch b_;
};

}  // namespace

WorkerLoopStats RunWorkerLoop(const WorkerLoopOptions& o, VecEnv& env, ActingPolicy* policy,
                              WorkerTransport& transport, const std::atomic<bool>& stop) {
  if (!policy && !o.act_randomly) {
    throw std::invalid_argument("RunWorkerLoop: a policy is needed unless act_randomly is set");
  }
  const int E = env.num_envs(), D = env.obs_dim(), A = env.num_actions();
  if (o.epsilon.size() != 1 && o.epsilon.size() != static_cast<size_t>(E)) {
    throw std::invalid_argument(
        "RunWorkerLoop: epsilon needs 1 or num_envs = " + std::to_string(E) + " values, got " +
        std::to_string(o.epsilon.size()));
  }
  std::vector<float> epsilon(E);  // [E]
  for (int e = 0; e < E; ++e) epsilon[e] = o.epsilon.size() == 1 ? o.epsilon[0] : o.epsilon[e];
  std::vector<int32_t> actions(E);                           // [E]
  std::vector<float> acted_obs(static_cast<size_t>(E) * D);  // [E, D] s_t, kept across the step
  std::vector<EpisodeEnd> ended;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int32_t> random_action(0, A - 1);

  if (o.n_step < 1 || o.n_step > 255) {
    throw std::invalid_argument("RunWorkerLoop: n_step must be in [1, 255], got " +
                                std::to_string(o.n_step));
  }
  WorkerLoopStats s;
  BatchBuilder builder(o, D);
  std::unique_ptr<learner::NStepAccumulator> nstep;
  if (o.n_step > 1) nstep = std::make_unique<learner::NStepAccumulator>(E, o.n_step, o.gamma, D);
  uint64_t sequence = 0;
  bool have_weights = false;
  WeightsMessage weights;
  ActorReports reports({o.run_id, o.worker_id, o.incarnation, o.heartbeat_s, o.path_points},
                       env.outcome_names(), transport);
  // Transitions written while no learner listens are lost: wait (heartbeating) until one is there.
  auto wait_for_learner = [&] {
    if (transport.LearnerConnected()) return;
    ++s.learner_waits;
    while (!stop.load(std::memory_order_relaxed) && !transport.LearnerConnected()) {
      reports.Status(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  // A write that times out (the learner is behind: back-pressure) is retried with the same
  // sequence number, so that a slow learner slows the actors down instead of losing samples.
  // The worker heartbeats between retries: one held back longer than transport.lost_after_s
  // (many workers, a learner short of CPU) is throttled, not lost.
  auto publish_batch = [&] {
    TransitionBatch& b = builder.batch();
    b.sequence = sequence;
    b.policy_version = s.policy_version;
    while (!transport.PublishTransitions(b)) {
      ++s.publish_retries;
      if (stop.load(std::memory_order_relaxed)) {
        ++s.publish_failures;
        break;
      }
      reports.Status(s);
    }
    ++sequence;
    ++s.batches_sent;
  };
  wait_for_learner();
  env.Reset();
  reports.Status(s);
  while (!stop.load(std::memory_order_relaxed) &&
         (o.max_env_steps == 0 || s.env_steps < o.max_env_steps)) {
    if (policy && transport.PollWeights(s.policy_version, &weights)) {
      std::string why;
      if (policy->Load(weights, &why)) {
        have_weights = true;
        s.policy_version = weights.version;
        ++s.weights_loaded;
      } else {
        ++s.weights_rejected;
        spdlog::warn("worker {}: rejected weights version {}: {}", o.worker_id, weights.version,
                     why);
      }
    }
    // Until the first weights arrive the actor explores uniformly (Ape-X actors start likewise).
    if (!o.act_randomly && have_weights) policy->Act(env.obs(), E, actions.data());
    for (int e = 0; e < E; ++e) {
      if (o.act_randomly || !have_weights || uniform(rng) < epsilon[e])
        actions[e] = random_action(rng);
    }
    env.Guide(o.demo_fraction, actions);
    std::copy(env.obs(), env.obs() + acted_obs.size(), acted_obs.begin());
    env.Step(actions);
    ended.clear();
    env.TakeEnded(&ended);
    s.env_steps += E;
    const float* reward = env.reward();
    const uint8_t* terminal = env.terminal();
    const uint8_t* truncated = env.truncated();
    for (int e = 0; e < E; ++e) {
      const float* acted = &acted_obs[static_cast<size_t>(e) * D];
      const float* next = env.next_obs(e);
      if (nstep) {
        // Finished n-step transitions (m <= n steps; flushed at episode ends) go out as they come.
        nstep->Push(e, {acted, static_cast<size_t>(D)}, actions[e], reward[e],
                    {next, static_cast<size_t>(D)}, terminal[e] != 0, truncated[e] != 0,
                    [&](std::span<const float> o_t, int32_t a, float ret,
                        std::span<const float> o_tm, bool term, int m) {
                      builder.Add(o_t.data(), o_tm.data(), a, ret, term, !term && truncated[e], m);
                      if (builder.full()) {
                        publish_batch();
                        builder.Clear();
                      }
                    });
        continue;
      }
      builder.Add(acted, next, actions[e], reward[e], terminal[e], truncated[e]);
      if (builder.full()) {
        publish_batch();
        builder.Clear();
      }
    }
    for (EpisodeEnd& end : ended) {
      if (policy) policy->EndEpisode(end.env);  // a recurrent policy starts the next one afresh
      if (o.epsilon_decay > 0) {
        for (float& eps : epsilon) {
          eps = std::max<float>(o.epsilon_min, eps * (1.0 - o.epsilon_decay));
        }
      }
      reports.Episode(end, s.policy_version, s);
    }
    if (reports.StatusIfDue(s)) wait_for_learner();
  }
  if (!builder.empty()) publish_batch();  // the last partial batch: every env step is delivered
  reports.Status(s);
  return s;
}

}  // namespace wingman::transport
