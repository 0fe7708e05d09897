// The learner's DDS role: readers for transitions, rollout segments, episodes and worker status,
// drained by one thread (a WaitSet, so no Fast DDS receive thread ever blocks) into the LearnerInbox;
// writers for weights and metrics.
#include <atomic>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <thread>

#include "transport/convert_dds.h"
#include "transport/participant_dds.h"
#include "transport/transport_dds.h"
#include "wingmanPubSubTypes.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

class LearnerDds final : public LearnerTransport {
 public:
  LearnerDds(const TransportOptions& options, const std::string& run_id, TransitionSpec spec)
      : inbox_(run_id, spec, options.inbox_batches, options.lost_after_s),
        participant_(options, options.participant_profile) {
    auto* transitions = participant_.MakeTopic(
        kTransitionsTopic, dds::TypeSupport(new idl::TransitionBatchPubSubType()));
    auto* segments =
        participant_.MakeTopic(kSegmentsTopic, dds::TypeSupport(new idl::RolloutSegmentPubSubType()));
    auto* episodes = participant_.MakeTopic(kEpisodesTopic,
                                            dds::TypeSupport(new idl::EpisodeSummaryPubSubType()));
    auto* status =
        participant_.MakeTopic(kStatusTopic, dds::TypeSupport(new idl::WorkerStatusPubSubType()));
    auto* weights =
        participant_.MakeTopic(kWeightsTopic, dds::TypeSupport(new idl::WeightsPubSubType()));
    auto* metrics = participant_.MakeTopic(kMetricsTopic,
                                           dds::TypeSupport(new idl::LearnerMetricsPubSubType()));
    transitions_ = participant_.MakeReader(transitions, "wingman_transitions_reader");
    segments_ = participant_.MakeReader(segments, "wingman_segments_reader");
    episodes_ = participant_.MakeReader(episodes, "wingman_episodes_reader");
    status_ = participant_.MakeReader(status, "wingman_status_reader");
    weights_ = participant_.MakeWriter(weights, "wingman_weights_writer");
    metrics_ = participant_.MakeWriter(metrics, "wingman_status_writer");
    for (dds::DataReader* r : {transitions_, segments_, episodes_, status_}) {
      r->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
      wait_set_.attach_condition(r->get_statuscondition());
    }
    wait_set_.attach_condition(stop_);
    drain_ = std::thread([this] { DrainLoop(); });
  }

  ~LearnerDds() override {
    stopping_ = true;
    inbox_.Close();  // unblocks a drain waiting for room in the queue
    stop_.set_trigger_value(true);
    drain_.join();
    for (dds::DataReader* r : {transitions_, segments_, episodes_, status_}) {
      wait_set_.detach_condition(r->get_statuscondition());
    }
    wait_set_.detach_condition(stop_);
    // The participant's destructor deletes its contained entities.
  }

  LearnerInbox& inbox() override { return inbox_; }

  bool PublishWeights(const WeightsMessage& weights) override {
    idl::Weights sample;
    ToIdl(weights, &sample);
    return weights_->write(&sample);
  }
  bool PublishMetrics(const LearnerMetricsMessage& metrics) override {
    idl::LearnerMetrics sample;
    ToIdl(metrics, &sample);
    return metrics_->write(&sample);
  }

 private:
  void DrainLoop() {
    dds::ConditionSeq active;
    idl::TransitionBatch transition;
    idl::RolloutSegment segment;
    idl::EpisodeSummary episode;
    idl::WorkerStatus status;
    dds::SampleInfo info;
    bool more = false;  // transitions left after a bounded pass: do not wait for a new trigger
    while (!stopping_) {
      if (!more) wait_set_.wait(active, eprosima::fastrtps::Duration_t(0, 100000000));
      // Status first: a worker's heartbeat tells the inbox about a restart before its batches.
      while (!stopping_ && status_->take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        WorkerStatusMessage m;
        FromIdl(std::move(status), &m);
        inbox_.OnStatus(m);
      }
      while (!stopping_ &&
             episodes_->take_next_sample(&episode, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        EpisodeSummaryMessage m;
        FromIdl(std::move(episode), &m);
        inbox_.OnEpisode(std::move(m));
      }
      // Bounded per pass so heartbeats are not starved by a flood of transitions.
      more = false;
      for (int i = 0; i < 1024 && !stopping_; ++i) {
        if (transitions_->take_next_sample(&transition, &info) != ReturnCode_t::RETCODE_OK) break;
        more = i == 1023;
        if (!info.valid_data) continue;
        TransitionBatch m;
        FromIdl(std::move(transition), &m);
        inbox_.OnTransitions(std::move(m));
      }
      for (int i = 0; i < 64 && !stopping_; ++i) {
        if (segments_->take_next_sample(&segment, &info) != ReturnCode_t::RETCODE_OK) break;
        more = more || i == 63;
        if (!info.valid_data) continue;
        RolloutSegment m;
        FromIdl(std::move(segment), &m);
        inbox_.OnSegment(std::move(m));
      }
    }
  }

  LearnerInbox inbox_;
  ParticipantDds participant_;
  dds::DataReader* transitions_ = nullptr;
  dds::DataReader* segments_ = nullptr;
  dds::DataReader* episodes_ = nullptr;
  dds::DataReader* status_ = nullptr;
  dds::DataWriter* weights_ = nullptr;
  dds::DataWriter* metrics_ = nullptr;
  dds::WaitSet wait_set_;
  dds::GuardCondition stop_;
  std::atomic<bool> stopping_{false};
  std::thread drain_;
};

std::unique_ptr<LearnerTransport> MakeDdsLearnerTransport(const TransportOptions& options,
                                                          const std::string& run_id,
                                                          TransitionSpec spec) {
  return std::make_unique<LearnerDds>(options, run_id, spec);
}

}  // namespace wingman::transport
