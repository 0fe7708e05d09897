// The in-process transport: workers and the learner are threads of one process; transitions go
// through the learner's LearnerInbox (a bounded queue), weights through a latest-value slot.
// Same interfaces, same validation and bookkeeping as over DDS; only the wiring differs.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>

#include "transport/transport.h"

namespace wingman::transport {

class InProcHub {
 public:
  InProcHub(std::string run_id, TransitionSpec spec, const TransportOptions& options);

  std::unique_ptr<LearnerTransport> MakeLearner();
  std::unique_ptr<WorkerTransport> MakeWorker();

  LearnerInbox& inbox() { return inbox_; }
  // The latest weights and metrics published by the learner (for tests and the display).
  std::shared_ptr<const WeightsMessage> latest_weights() const;
  std::shared_ptr<const LearnerMetricsMessage> latest_metrics() const;

 private:
  friend class InProcLearner;
  friend class InProcWorker;
  LearnerInbox inbox_;
  mutable std::mutex mutex_;
  std::shared_ptr<const WeightsMessage> weights_;
  std::shared_ptr<const LearnerMetricsMessage> metrics_;
};

}  // namespace wingman::transport
