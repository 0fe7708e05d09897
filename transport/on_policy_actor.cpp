#include "transport/on_policy_actor.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

#include "learner/train_config.h"
#include "transport/worker_loop.h"
#include "transport/worker_process.h"

namespace wingman::transport {

uint32_t SegmentsPerVersion(const AppConfig& config) {
  if (config.train.algo == "a2c") return 1;
  if (config.train.algo == "ppo") {
    const uint32_t n = std::max<uint32_t>(1, config.launch.workers);
    return (static_cast<uint32_t>(config.ppo.segments_per_update) + n - 1) / n;
  }
  return 0;
}

int RolloutStepsOf(const AppConfig& config) {
  return config.train.algo == "ppo" ? config.ppo.rollout_steps : config.a3c.rollout_steps;
}

OnPolicySegmentActor::OnPolicySegmentActor(const learner::nn::ActorCriticSpec& spec, VecEnv* env,
                                           uint64_t seed, uint32_t worker_id)
    : env_(env), actor_(spec, env, seed, worker_id), arch_(spec.ToString()) {}

bool OnPolicySegmentActor::Load(const WeightsMessage& w, std::string* why) {
  const size_t want = actor_.network().parameters().size();
  if (w.architecture != arch_ || w.params.size() != want) {
    *why = "weights of '" + w.architecture + "' (" + std::to_string(w.params.size()) +
           " parameters), this worker runs '" + arch_ + "' (" + std::to_string(want) + ")";
    return false;
  }
  actor_.SetWeights(w.params, w.version);
  return true;
}

void OnPolicySegmentActor::Collect(int steps, RolloutSegment* segment,
                                   std::vector<EpisodeEnd>* ended) {
  actor_.Collect(steps, segment, ended);
}

std::span<const char* const> OnPolicySegmentActor::outcome_names() const {
  return env_->outcome_names();
}

int RunOnPolicyWorkerProcess(const WorkerProcess& p) {
  const AppConfig& config = p.config;
  const uint32_t id = p.id;
  VecEnv& env = p.env;
  const learner::nn::ActorCriticSpec spec =
      learner::OnPolicySpec(learner::OnPolicyConfigOf(config), env.obs_dim(), env.num_actions());
  OnPolicySegmentActor actor(spec, &env, config.seed + 7919 * (uint64_t{id} + 1), id);
  SegmentLoopOptions o;
  o.worker_id = id;
  o.incarnation = static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch() /
                                        std::chrono::nanoseconds(1));
  o.run_id = p.run_id;
  o.rollout_steps = RolloutStepsOf(config);
  o.segments_per_version = SegmentsPerVersion(config);
  o.heartbeat_s = config.transport.heartbeat_s;
  o.path_points = config.launch.path_points;
  auto transport = p.make_transport();
  spdlog::info("worker {} (pid {}): {} {} training scenarios, {} envs, segments of {} steps, {} "
               "per version (0: no limit), ready in {:.1f} s",
               id, ::getpid(), config.train.algo, p.train_scenarios, env.num_envs(), o.rollout_steps,
               o.segments_per_version,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - p.t0).count());
  const WorkerLoopStats s = RunSegmentWorkerLoop(o, actor, *transport, p.stop);
  spdlog::info("worker {} done: {} env steps, {} episodes, {} segments, {} retries, {} failures, "
               "{} weights loaded ({} rejected), policy version {}, waited {} times ({:.1f} s) "
               "for a new version",
               id, s.env_steps, s.episodes, s.segments_sent, s.publish_retries, s.publish_failures,
               s.weights_loaded, s.weights_rejected, s.policy_version, s.version_waits,
               s.version_wait_s);
  return 0;
}

}  // namespace wingman::transport
