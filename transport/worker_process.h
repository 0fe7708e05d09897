// The worker process of a distributed run (`wingman worker`), for both families: the DQN family
// acts epsilon-greedily and sends transition batches (dqn_worker.cpp), the on-policy family acts
// with its policy and sends whole rollout segments (on_policy_actor.cpp).
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/app_config.h"
#include "common/vec_env.h"
#include "transport/transport.h"

namespace wingman::transport {

// What `wingman worker` hands the worker process, its environments made.
struct WorkerProcess {
  const AppConfig& config;
  uint32_t id;
  const std::string& run_id;
  VecEnv& env;             // its EnvBatch of launch.envs_per_worker environments
  size_t train_scenarios;  // scenarios of its training set (for the log)
  std::chrono::steady_clock::time_point t0;  // when the worker started (it logs its start-up time)
  const std::atomic<bool>& stop;
  WorkerTransportFactory make_transport;
};

int RunDqnWorkerProcess(const WorkerProcess& p);
int RunOnPolicyWorkerProcess(const WorkerProcess& p);

}  // namespace wingman::transport
