// The worker's DDS role: writers for transitions, episodes and status; a reader for weights.
// All in the run's partition. Weights are loaded only from the run's learner: with the run key,
// those whose HMAC verifies (transport/weights_auth.h); without it, those of the first learner
// participant heard from, until its writer is no longer matched (a restarted learner). Weights
// with a non-finite parameter are refused either way.
#include <fastrtps/rtps/common/InstanceHandle.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <vector>

#include "transport/convert_dds.h"
#include "transport/participant_dds.h"
#include "transport/transport_dds.h"
#include "transport/weights_auth.h"
#include "wingmanPubSubTypes.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

class WorkerDds final : public WorkerTransport {
 public:
  WorkerDds(const TransportOptions& options, std::string run_id)
      : run_id_(std::move(run_id)),
        key_(RunKeyFromEnvironment()),
        participant_(options, options.worker_participant_profile, RunPartition(run_id_)) {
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
      WeightsMessage candidate;
      FromIdl(std::move(sample), &candidate);
      const SourceId source = SourceOf(info);
      WeightsVerdict verdict = CheckWeights(key_, candidate);
      if (verdict == WeightsVerdict::kAccepted && !key_ && !FromPinnedLearner(source)) {
        verdict = WeightsVerdict::kBadSignature;  // another participant than the run's learner
      }
      if (verdict != WeightsVerdict::kAccepted) {
        if (refused_++ < 10) {
          spdlog::warn("worker: refused weights version {} of run {}: {}", candidate.version,
                       candidate.run_id, ToString(verdict));
        }
        continue;
      }
      *out = std::move(candidate);
      have_version = out->version;
      got = true;
    }
    return got;
  }
  uint64_t foreign_weights() const override { return foreign_; }
  uint64_t refused_weights() const override { return refused_; }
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
  // Without a run key: true if `source` is the learner participant this worker follows, pinning
  // the first one heard from, and the next one once the pinned learner's writer is unmatched.
  bool FromPinnedLearner(const SourceId& source) {
    if (pinned_ && *pinned_ == source) return true;
    if (pinned_) {
      std::vector<dds::InstanceHandle_t> writers;
      weights_->get_matched_publications(writers);
      for (const auto& h : writers) {
        SourceId prefix;
        const eprosima::fastrtps::rtps::octet* guid = h.value;  // GUID: 12-byte prefix, entity
        std::copy(guid, guid + prefix.size(), prefix.begin());
        if (prefix == *pinned_) return false;  // the run's learner is still there
      }
      spdlog::info("worker: the learner that sent the weights is gone; following the next one");
    }
    pinned_ = source;
    return true;
  }

  const std::string run_id_;
  const std::optional<RunKey> key_;
  std::optional<SourceId> pinned_;
  uint64_t refused_ = 0;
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
