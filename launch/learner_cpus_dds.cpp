#include "launch/learner_cpus_dds.h"

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "launch/learner_cpus.h"
#include "transport/transport_dds.h"

namespace wingman::launch {

std::unique_ptr<transport::LearnerTransport> MakeLearnerTransportOffTrainingCpus(
    const transport::TransportOptions& options, uint32_t learner_cpus, const std::string& run_id,
    const transport::TransitionSpec& spec) {
  std::unique_ptr<transport::LearnerTransport> made;
  const transport::CpuSplit split = StartThreadsOffTrainingCpus(
      learner_cpus, [&] { made = transport::MakeDdsLearnerTransport(options, run_id, spec); });
  if (!split.empty()) {
    spdlog::info("training thread on CPUs {}, DDS threads on CPUs {} (launch.learner_cpus)",
                 fmt::join(split.last, ","), fmt::join(split.rest, ","));
  }
  return made;
}

}  // namespace wingman::launch
