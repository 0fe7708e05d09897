#include "transport/inproc_transport.h"

namespace wingman::transport {

class InProcLearner final : public LearnerTransport {
 public:
  explicit InProcLearner(InProcHub& hub) : hub_(hub) {}
  LearnerInbox& inbox() override { return hub_.inbox_; }
  bool PublishWeights(const WeightsMessage& weights) override {
    auto copy = std::make_shared<const WeightsMessage>(weights);
    std::lock_guard lock(hub_.mutex_);
    hub_.weights_ = std::move(copy);
    return true;
  }
  bool PublishMetrics(const LearnerMetricsMessage& metrics) override {
    auto copy = std::make_shared<const LearnerMetricsMessage>(metrics);
    std::lock_guard lock(hub_.mutex_);
    hub_.metrics_ = std::move(copy);
    return true;
  }

 private:
  InProcHub& hub_;
};

class InProcWorker final : public WorkerTransport {
 public:
  explicit InProcWorker(InProcHub& hub) : hub_(hub) {}
  bool PublishTransitions(const TransitionBatch& batch) override {
    TransitionBatch copy = batch;
    hub_.inbox_.OnTransitions(std::move(copy));
    return true;
  }
  bool PublishSegment(const RolloutSegment& segment) override {
    RolloutSegment copy = segment;
    hub_.inbox_.OnSegment(std::move(copy));
    return true;
  }
  bool PublishEpisode(const EpisodeSummaryMessage& episode) override {
    EpisodeSummaryMessage copy = episode;
    hub_.inbox_.OnEpisode(std::move(copy));
    return true;
  }
  bool PublishStatus(const WorkerStatusMessage& status) override {
    hub_.inbox_.OnStatus(status);
    return true;
  }
  bool PollWeights(uint64_t have_version, WeightsMessage* out) override {
    std::shared_ptr<const WeightsMessage> w = hub_.latest_weights();
    if (!w || w->version <= have_version) return false;
    if (w->run_id != hub_.inbox_.run_id()) {
      if (w->version != last_foreign_version_) ++foreign_;
      last_foreign_version_ = w->version;
      return false;
    }
    *out = *w;
    return true;
  }
  uint64_t foreign_weights() const override { return foreign_; }
  bool LearnerConnected() override { return true; }

 private:
  InProcHub& hub_;
  uint64_t foreign_ = 0;
  uint64_t last_foreign_version_ = 0;
};

InProcHub::InProcHub(std::string run_id, TransitionSpec spec, const TransportOptions& options)
    : inbox_(std::move(run_id), spec, options.inbox_batches, options.WorkerLiveness()) {}

std::unique_ptr<LearnerTransport> InProcHub::MakeLearner() {
  return std::make_unique<InProcLearner>(*this);
}
std::unique_ptr<WorkerTransport> InProcHub::MakeWorker() {
  return std::make_unique<InProcWorker>(*this);
}

std::shared_ptr<const WeightsMessage> InProcHub::latest_weights() const {
  std::lock_guard lock(mutex_);
  return weights_;
}
std::shared_ptr<const LearnerMetricsMessage> InProcHub::latest_metrics() const {
  std::lock_guard lock(mutex_);
  return metrics_;
}

}  // namespace wingman::transport
