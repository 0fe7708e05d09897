// The worker process of the DQN family (Ape-X actor): epsilon-greedy acting with the latest
// broadcast weights (Ape-X eps_i per environment by default), transition batches with n-step
// returns, heartbeats and one summary per finished episode (transport/worker_process.h).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>

#include "learner/acting_policy.h"
#include "learner/exploration.h"
#include "learner/nn/network.h"
#include "transport/actor_learner.h"
#include "transport/worker_loop.h"
#include "transport/worker_process.h"

namespace wingman::transport {
namespace {

// The acting copy of the Q-network (learner::GreedyQPolicy); accepts only weights of its own
// architecture.
class BroadcastQPolicy final : public ActingPolicy {
 public:
  explicit BroadcastQPolicy(const learner::nn::NetworkSpec& spec)
      : greedy_(spec), arch_(spec.ToString()) {}
  bool Load(const WeightsMessage& w, std::string* why) override {
    const int64_t count = greedy_.net().parameter_count();
    if (w.architecture != arch_ || static_cast<int64_t>(w.params.size()) != count) {
      *why = "weights of '" + w.architecture + "' (" + std::to_string(w.params.size()) +
             " parameters), this worker runs '" + arch_ + "' (" + std::to_string(count) + ")";
      return false;
    }
    greedy_.net().SetParameters(w.params);
    return true;
  }
  int obs_dim() const override { return greedy_.obs_dim(); }
  int num_actions() const override { return greedy_.num_actions(); }
  std::string architecture() const override { return arch_; }
  void Act(const float* obs, int num_envs, int32_t* actions) override {
    greedy_.Act(obs, num_envs, actions);
  }

 private:
  learner::GreedyQPolicy greedy_;
  std::string arch_;
};

}  // namespace

int RunDqnWorkerProcess(const WorkerProcess& p) {
  const AppConfig& config = p.config;
  VecEnv& env = p.env;
  const int E = env.num_envs();
  auto spec = learner::nn::NetworkSpec::From(config.network, env.obs_dim(), env.num_actions());
  // The learner's network (learner::MakeQLearner): dueling is Double DQN with the dueling head.
  // Built from config.network alone, a dueling run's worker would reject every broadcast and act
  // with its initial weights for the whole run.
  if (config.train.algo == "dueling") spec.head = learner::nn::Head::kDueling;
  BroadcastQPolicy policy(spec);

  WorkerLoopOptions o;
  o.worker_id = p.id;
  o.incarnation = static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch() /
                                        std::chrono::nanoseconds(1));
  o.run_id = p.run_id;
  o.batch_transitions = config.transport.batch_transitions;
  o.heartbeat_s = config.transport.heartbeat_s;
  o.path_points = config.launch.path_points;
  o.seed = config.seed + 7919 * (uint64_t{p.id} + 1);
  const auto& ex = config.explore;
  if (config.launch.exploration == "apex") {
    const int actors = static_cast<int>(config.launch.workers) * E;
    o.epsilon.resize(E);
    for (int e = 0; e < E; ++e) {
      o.epsilon[e] = static_cast<float>(learner::ApexEpsilon(static_cast<int>(p.id) * E + e,
                                                             actors, ex.apex_base, ex.apex_alpha));
    }
  } else if (ex.schedule == "apex") {
    o.epsilon.resize(E);
    for (int e = 0; e < E; ++e) {
      o.epsilon[e] = static_cast<float>(learner::ApexEpsilon(e, E, ex.apex_base, ex.apex_alpha));
    }
  } else {
    o.epsilon = {static_cast<float>(ex.epsilon_start)};
    o.epsilon_decay = ex.epsilon_decay;
    o.epsilon_min = ex.epsilon_min;
  }
  o.demo_fraction = ex.demo_fraction;
  o.n_step = config.replay.n_step;  // Ape-X: the actors compute the n-step returns
  o.gamma = config.dqn.gamma;
  auto transport = p.make_transport();
  spdlog::info(
      "worker {} (pid {}): {} training scenarios, {} envs, epsilon {:.4f}..{:.4f}, "
      "ready in {:.1f} s",
      p.id, ::getpid(), p.train_scenarios, E, o.epsilon.front(), o.epsilon.back(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - p.t0).count());
  const WorkerLoopStats s = RunWorkerLoop(o, env, &policy, *transport, p.stop);
  spdlog::info(
      "worker {} done: {} env steps, {} episodes, {} batches, {} retries, {} failures, "
      "{} weights loaded ({} rejected, {} refused), policy version {}",
      p.id, s.env_steps, s.episodes, s.batches_sent, s.publish_retries, s.publish_failures,
      s.weights_loaded, s.weights_rejected, transport->refused_weights(), s.policy_version);
  return 0;
}

}  // namespace wingman::transport
