// The worker's DDS role: writers for transitions, episodes and status; a reader for weights.
#include <atomic>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "transport/convert_dds.h"
#include "transport/participant_dds.h"
#include "transport/transport_dds.h"
#include "wingmanPubSubTypes.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

class WorkerDds final : public WorkerTransport {
 public:
  WorkerDds(const TransportOptions& options, std::string run_id)
      : run_id_(std::move(run_id)), participant_(options, options.worker_participant_profile) {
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
    transitions_ = participant_.MakeWriter(transitions, "wingman_transitions_writer");
    segments_ = participant_.MakeWriter(segments, "wingman_segments_writer");
    episodes_ = participant_.MakeWriter(episodes, "wingman_episodes_writer");
    status_ = participant_.MakeWriter(status, "wingman_status_writer");
    weights_ = participant_.MakeReader(weights, "wingman_weights_reader");
  }

  ~WorkerDds() override {
    // Let the learner acknowledge what is in flight first: deleting a writer with a long
    // unacknowledged KEEP_ALL history makes Fast DDS 2.9 spin in its heartbeat gap builder.
    transitions_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    segments_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    episodes_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  }

  bool PublishTransitions(const TransitionBatch& batch) override {
    ToIdl(batch, &transition_sample_);
    return transitions_->write(&transition_sample_);
  }
  bool PublishSegment(const RolloutSegment& segment) override {
    ToIdl(segment, &segment_sample_);
    return segments_->write(&segment_sample_);
  }
  bool PublishEpisode(const EpisodeSummaryMessage& episode) override {
    idl::EpisodeSummary sample;
    ToIdl(episode, &sample);
    return episodes_->write(&sample);
  }
  bool PublishStatus(const WorkerStatusMessage& status) override {
    idl::WorkerStatus sample;
    ToIdl(status, &sample);
    return status_->write(&sample);
  }
  bool PollWeights(uint64_t have_version, WeightsMessage* out) override {
    bool got = false;
    idl::Weights sample;
    dds::SampleInfo info;
    while (weights_->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (sample.run_id() != run_id_) {
        ++foreign_;
        continue;
      }
      if (sample.version() <= have_version) continue;
      FromIdl(std::move(sample), out);
      have_version = out->version;
      got = true;
    }
    return got;
  }
  uint64_t foreign_weights() const override { return foreign_; }
  // The learner reads both topics; a worker of either family waits for both to match.
  bool LearnerConnected() override {
    dds::PublicationMatchedStatus status;
    for (dds::DataWriter* w : {transitions_, segments_}) {
      if (w->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK ||
          status.current_count == 0)
        return false;
    }
    return true;
  }

 private:
  const std::string run_id_;
  ParticipantDds participant_;
  dds::DataWriter* transitions_ = nullptr;
  dds::DataWriter* segments_ = nullptr;
  dds::DataWriter* episodes_ = nullptr;
  dds::DataWriter* status_ = nullptr;
  dds::DataReader* weights_ = nullptr;
  idl::TransitionBatch transition_sample_;  // reused: keeps its arrays' capacity
  idl::RolloutSegment segment_sample_;
  uint64_t foreign_ = 0;
};

std::unique_ptr<WorkerTransport> MakeDdsWorkerTransport(const TransportOptions& options,
                                                        const std::string& run_id) {
  return std::make_unique<WorkerDds>(options, run_id);
}

}  // namespace wingman::transport
