// The learner's DDS role: readers for transitions, rollout segments, episodes and worker status,
// drained by one thread (a WaitSet, so no Fast DDS receive thread ever blocks) into the
// LearnerInbox; writers for weights and metrics. With transport.weights_async the weights are
// written by a thread of their own: the training thread only leaves a copy in a slot (the newest
// replaces one not yet written; readers keep only the last anyway, KEEP_LAST 1), so that the
// serialisation and the delivery to N readers run on the DDS threads' CPUs, not on the training
// thread's. Every reader and writer is in the run's DDS partition (other runs' samples are never
// delivered), every sample is handed to the inbox with the participant that wrote it (worker
// ids belong to writers: learner_inbox.h), and the weights carry the run key's HMAC.
#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <thread>

#include "transport/convert_dds.h"
#include "transport/participant_dds.h"
#include "transport/transport_dds.h"
#include "transport/weights_auth.h"
#include "wingmanPubSubTypes.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

class LearnerDds final : public LearnerTransport {
 public:
  LearnerDds(const TransportOptions& options, const std::string& run_id, TransitionSpec spec)
      : key_(RunKeyFromEnvironment()),
        inbox_(run_id, spec, options.inbox_batches, options.WorkerLiveness()),
        participant_(options, options.participant_profile, RunPartition(run_id)) {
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
    if (options.weights_async) weights_thread_ = std::thread([this] { WeightsLoop(); });
  }

  ~LearnerDds() override {
    if (weights_thread_.joinable()) {
      {
        std::lock_guard<std::mutex> lock(weights_mutex_);
        weights_closing_ = true;  // the loop still writes what is pending (the final weights)
      }
      weights_cv_.notify_one();
      weights_thread_.join();
    }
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

  // Asynchronous: true once the weights are in the slot; the writing thread logs a failed write
  // (and writes the next version all the same).
  bool PublishWeights(const WeightsMessage& weights) override {
    if (!weights_thread_.joinable()) return WriteWeights(weights);
    {
      std::lock_guard<std::mutex> lock(weights_mutex_);
      pending_weights_.run_id = weights.run_id;  // into the slot's buffers
      pending_weights_.version = weights.version;
      pending_weights_.architecture = weights.architecture;
      pending_weights_.params.assign(weights.params.begin(), weights.params.end());
      weights_pending_ = true;
    }
    weights_cv_.notify_one();
    return true;
  }
  bool PublishMetrics(const LearnerMetricsMessage& metrics) override {
    idl::LearnerMetrics sample;
    ToIdl(metrics, &sample);
    return metrics_->write(&sample);
  }

 private:
  bool WriteWeights(const WeightsMessage& weights) {
    ToIdl(weights, &weights_sample_);
    if (key_) {
      const WeightsMac mac = SignWeights(*key_, weights);
      weights_sample_.mac().assign(mac.begin(), mac.end());
    }
    return weights_->write(&weights_sample_);
  }

  void WeightsLoop() {
    WeightsMessage w;
    std::unique_lock<std::mutex> lock(weights_mutex_);
    while (true) {
      weights_cv_.wait(lock, [this] { return weights_pending_ || weights_closing_; });
      if (!weights_pending_) break;    // closing, nothing pending
      std::swap(w, pending_weights_);  // the slot keeps the buffers of the last one written
      weights_pending_ = false;
      lock.unlock();
      if (!WriteWeights(w)) spdlog::warn("learner: weights version {} not published", w.version);
      lock.lock();
    }
  }

  // How long the drain thread waits for room in a full inbox before it takes heartbeats again.
  static constexpr std::chrono::milliseconds kFullWait{10};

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
        inbox_.OnStatus(m, SourceOf(info));
      }
      while (!stopping_ &&
             episodes_->take_next_sample(&episode, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        EpisodeSummaryMessage m;
        FromIdl(std::move(episode), &m);
        inbox_.OnEpisode(std::move(m), SourceOf(info));
      }
      // Bounded per pass so heartbeats are not starved by a flood of transitions. A sample is
      // taken only when the inbox has room for it: while the inbox is full the samples wait in
      // the reader's history (which, full in turn, holds the writers back), and this thread
      // goes on taking heartbeats and episodes. (Waiting inside OnTransitions instead, for up
      // to 1024 samples in a row, would hold the heartbeats back for seconds at the replay
      // ratio's pace: 3.3 s on median and up to 8 s at N = 2.)
      more = false;
      bool transitions_full = false, segments_full = false;
      for (int i = 0; i < 1024 && !stopping_; ++i) {
        if (!inbox_.HasTransitionRoom()) {
          transitions_full = true;
          break;
        }
        if (transitions_->take_next_sample(&transition, &info) != ReturnCode_t::RETCODE_OK) break;
        more = i == 1023;
        if (!info.valid_data) continue;
        TransitionBatch m;
        FromIdl(std::move(transition), &m);
        inbox_.OnTransitions(std::move(m), SourceOf(info));
      }
      for (int i = 0; i < 64 && !stopping_; ++i) {
        if (!inbox_.HasSegmentRoom()) {
          segments_full = true;
          break;
        }
        if (segments_->take_next_sample(&segment, &info) != ReturnCode_t::RETCODE_OK) break;
        more = more || i == 63;
        if (!info.valid_data) continue;
        RolloutSegment m;
        FromIdl(std::move(segment), &m);
        inbox_.OnSegment(std::move(m), SourceOf(info));
      }
      // Full: wait for room (woken as soon as the learner drains), at most kFullWait, then take
      // heartbeats again and try once more, without waiting for a new DDS trigger.
      if (transitions_full && !stopping_) {
        inbox_.WaitForTransitionRoom(kFullWait);
        more = true;
      } else if (segments_full && !stopping_) {
        inbox_.WaitForSegmentRoom(kFullWait);
        more = true;
      }
    }
  }

  const std::optional<RunKey> key_;  // signs the weights (transport/weights_auth.h)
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
  idl::Weights weights_sample_;  // written by one thread: the caller's or weights_thread_
  std::mutex weights_mutex_;
  std::condition_variable weights_cv_;
  WeightsMessage pending_weights_;  // the newest weights not yet written, if weights_pending_
  bool weights_pending_ = false;
  bool weights_closing_ = false;
  std::thread weights_thread_;
};

std::unique_ptr<LearnerTransport> MakeDdsLearnerTransport(const TransportOptions& options,
                                                          const std::string& run_id,
                                                          TransitionSpec spec) {
  return std::make_unique<LearnerDds>(options, run_id, spec);
}

}  // namespace wingman::transport
