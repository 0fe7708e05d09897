// The learner process's CPUs with launch.learner_cpus = k (the supervisor keeps the workers and
// the dashboard off the last k CPUs): its training thread runs there alone, and the threads that
// its transport starts (Fast DDS: receive, events, shared-memory listeners) run on the other
// CPUs, with the workers. Sharing the training thread's CPU, those threads take a measurable part
// of it at many workers (docs/performance.md).
#pragma once

#include <cstdint>
#include <functional>

#include "transport/process.h"

namespace wingman::launch {

// Runs `start_threads` with the calling thread on the CPUs other than the last `learner_cpus`,
// so that the threads it starts inherit them, then moves the calling thread to the last
// `learner_cpus` CPUs. With learner_cpus = 0, or no more CPUs than that, it only runs
// `start_threads` and leaves the CPU sets alone. Returns the split (empty: nothing was moved).
transport::CpuSplit StartThreadsOffTrainingCpus(uint32_t learner_cpus,
                                                const std::function<void()>& start_threads);

}  // namespace wingman::launch
