// The learner's DDS transport made with launch.learner_cpus applied (launch/learner_cpus.h):
// Fast DDS's threads on the other CPUs, the calling (training) thread on the last ones.
// This header includes no Fast DDS header.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "transport/transport.h"

namespace wingman::launch {

std::unique_ptr<transport::LearnerTransport> MakeLearnerTransportOffTrainingCpus(
    const transport::TransportOptions& options, uint32_t learner_cpus, const std::string& run_id,
    const transport::TransitionSpec& spec);

}  // namespace wingman::launch
