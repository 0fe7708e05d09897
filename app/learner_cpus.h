// The learner process's CPUs with launch.learner_cpus = k (wingman launch keeps the workers and
// the dashboard off the last k CPUs): its training thread runs there alone, and the threads Fast
// DDS starts (receive, events, shared-memory listeners) run on the other CPUs, with the workers.
// At 32 workers those threads took a sixth of the training thread's CPU when they shared it
// (runnable but waiting 18% of the time, /proc/PID/task/TID/schedstat, 2026-12-20).
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "app/app_config.h"
#include "transport/process.h"
#include "transport/transport_dds.h"

namespace wingman::app {

// Creates the learner's DDS transport with the calling (training) thread on the other CPUs, so
// that the threads it starts inherit them, then moves the calling thread to the last k CPUs.
// Without launch.learner_cpus, or with no more CPUs than k, the CPU sets are left alone.
inline std::unique_ptr<transport::LearnerTransport> MakeLearnerTransportOffTrainingCpus(
    const AppConfig& config, const std::string& run_id, const transport::TransitionSpec& spec) {
  const transport::CpuSplit split = transport::SplitLastCpus(config.launch.learner_cpus);
  if (split.empty()) return transport::MakeDdsLearnerTransport(config.transport, run_id, spec);
  transport::PinCallingThread(split.rest);
  auto made = transport::MakeDdsLearnerTransport(config.transport, run_id, spec);
  transport::PinCallingThread(split.last);
  spdlog::info("training thread on CPUs {}, DDS threads on CPUs {} (launch.learner_cpus)",
               fmt::join(split.last, ","), fmt::join(split.rest, ","));
  return made;
}

}  // namespace wingman::app
