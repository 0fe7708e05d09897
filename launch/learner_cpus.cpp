#include "launch/learner_cpus.h"

namespace wingman::launch {

transport::CpuSplit StartThreadsOffTrainingCpus(uint32_t learner_cpus,
                                                const std::function<void()>& start_threads) {
  const transport::CpuSplit split = transport::SplitLastCpus(learner_cpus);
  if (split.empty()) {
    start_threads();
    return split;
  }
  transport::PinCallingThread(split.rest);
  start_threads();
  transport::PinCallingThread(split.last);
  return split;
}

}  // namespace wingman::launch
