// The learner process of a distributed run (`wingman learner`), for both families: the DQN family
// trains from the workers' transition batches (dqn_learner.cpp), the on-policy family from their
// rollout segments (on_policy_learner.cpp). Both evaluate the greedy policy on `eval_env`, write
// checkpoints, training-state checkpoints and learner.json into the run folder, and keep their
// participant until stopped (LingerUntilStopped) once the result is written.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/app_config.h"
#include "common/run_dir.h"
#include "common/vec_env.h"
#include "transport/learner_service.h"
#include "transport/transport.h"

namespace wingman::transport {

// What `wingman learner` hands the learner process, with the run folder prepared.
struct LearnerProcess {
  const AppConfig& config;
  const RunDir& dir;
  std::string run_id;  // empty with `resume`: the checkpoint's
  bool resume = false;  // continue from the run's newest training-state checkpoint
  JsonlWriter& metrics;
  std::function<void(const nlohmann::json&)> log;  // each metrics and evaluation record
  const std::atomic<bool>& stop;
  VecEnv& eval_env;       // the evaluation environments (eval.set)
  size_t eval_scenarios;  // scenarios of the evaluation set
  LearnerTransportFactory make_transport;
  double linger_s = 0;  // after learner.json: keep the participant until `stop` or this long
};

int RunDqnLearnerProcess(const LearnerProcess& p);
int RunOnPolicyLearnerProcess(const LearnerProcess& p);

// What both families set alike in the learner service's options: the run id, the stops
// (train.budget, launch.max_seconds, launch.target_success), the periods and the checkpoint folder.
LearnerServiceOptions ServiceOptionsOf(const LearnerProcess& p, const std::string& run_id);

// One line of the learner's log for a metrics record (throughput, episodes, the inbox) or an
// evaluation record (its success rate): the `log` of `wingman learner`.
void LogLearnerProgress(const nlohmann::json& record);

// Each record of the service goes to metrics.jsonl and to the process's log.
std::function<void(const nlohmann::json&)> RecordAndLog(const LearnerProcess& p);

// The learner.json fields both families write.
nlohmann::json LearnerResultJson(const AppConfig& config, const LearnerServiceResult& r,
                                 LearnerTransport& transport);

// A learner process that has written its result keeps its DDS participant until `stop` (SIGTERM:
// `wingman launch` stops the workers first) or `seconds` pass. Fast DDS 2.9.1 can deadlock a
// worker whose reliable writer is blocked on a full history when the learner's reader leaves
// (StatefulWriter::matched_reader_remove against DataWriterImpl::write, a lock-order inversion
// fixed upstream later), so the learner leaves last.
void LingerUntilStopped(double seconds, const std::atomic<bool>& stop);

}  // namespace wingman::transport
