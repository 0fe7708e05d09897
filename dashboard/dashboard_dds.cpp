// The dashboard's DDS edge (see dashboard_dds.h): three BEST_EFFORT readers drained by one thread
// through a WaitSet, converted to plain messages by the transport's FromIdl, handed to the Hub.
#include "dashboard/dashboard_dds.h"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <spdlog/spdlog.h>

#include <atomic>
#include <thread>

#include "transport/convert_dds.h"
#include "transport/participant_dds.h"
#include "wingmanPubSubTypes.h"

namespace wingman::dashboard {

namespace dds = eprosima::fastdds::dds;
using namespace wingman::transport;  // NOLINT: the DDS edge of one .cpp file

namespace {

class SubscriberDds final : public DashboardSubscriber {
 public:
  SubscriberDds(const TransportOptions& options, Hub& hub, RunRecorder* recorder)
      : hub_(hub), recorder_(recorder), participant_(options, options.participant_profile) {
    LoadQosProfiles(WINGMAN_DASHBOARD_QOS_FILE);
    auto* episodes = participant_.MakeTopic(kEpisodesTopic,
                                            dds::TypeSupport(new idl::EpisodeSummaryPubSubType()));
    auto* status =
        participant_.MakeTopic(kStatusTopic, dds::TypeSupport(new idl::WorkerStatusPubSubType()));
    auto* metrics = participant_.MakeTopic(kMetricsTopic,
                                           dds::TypeSupport(new idl::LearnerMetricsPubSubType()));
    episodes_ = participant_.MakeReader(episodes, "wingman_dashboard_episodes_reader");
    status_ = participant_.MakeReader(status, "wingman_dashboard_status_reader");
    metrics_ = participant_.MakeReader(metrics, "wingman_dashboard_status_reader");
    for (dds::DataReader* r : {episodes_, status_, metrics_}) {
      r->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
      wait_set_.attach_condition(r->get_statuscondition());
    }
    wait_set_.attach_condition(stop_);
    drain_ = std::thread([this] { DrainLoop(); });
  }

  ~SubscriberDds() override {
    stopping_ = true;
    stop_.set_trigger_value(true);
    drain_.join();
    for (dds::DataReader* r : {episodes_, status_, metrics_}) {
      wait_set_.detach_condition(r->get_statuscondition());
    }
    wait_set_.detach_condition(stop_);
    // ParticipantDds deletes the readers, topics and the participant.
  }

  SubscriberStats stats() const override {
    return {episodes_seen_.load(), statuses_seen_.load(), metrics_seen_.load()};
  }

 private:
  void DrainLoop() {
    dds::ConditionSeq active;
    idl::EpisodeSummary episode;
    idl::WorkerStatus status;
    idl::LearnerMetrics metrics;
    dds::SampleInfo info;
    while (!stopping_) {
      wait_set_.wait(active, eprosima::fastrtps::Duration_t(0, 200000000));
      while (!stopping_ && status_->take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        WorkerStatusMessage m;
        FromIdl(std::move(status), &m);
        hub_.OnWorkerStatus(m);
        if (recorder_) recorder_->OnWorkerStatus(m, Hub::WallSeconds());
        ++statuses_seen_;
      }
      while (!stopping_ &&
             episodes_->take_next_sample(&episode, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        EpisodeSummaryMessage m;
        FromIdl(std::move(episode), &m);
        const double wall = Hub::WallSeconds();
        if (recorder_) recorder_->OnEpisode(m, wall);
        hub_.OnEpisode(m, wall);
        ++episodes_seen_;
      }
      while (!stopping_ && metrics_->take_next_sample(&metrics, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        LearnerMetricsMessage m;
        FromIdl(std::move(metrics), &m);
        hub_.OnLearnerMetrics(m);
        ++metrics_seen_;
      }
    }
  }

  Hub& hub_;
  RunRecorder* recorder_;
  ParticipantDds participant_;
  dds::DataReader* episodes_ = nullptr;
  dds::DataReader* status_ = nullptr;
  dds::DataReader* metrics_ = nullptr;
  dds::WaitSet wait_set_;
  dds::GuardCondition stop_;
  std::atomic<bool> stopping_{false};
  std::atomic<uint64_t> episodes_seen_{0}, statuses_seen_{0}, metrics_seen_{0};
  std::thread drain_;
};

}  // namespace

std::unique_ptr<DashboardSubscriber> MakeDdsDashboardSubscriber(const TransportOptions& options,
                                                                Hub& hub, RunRecorder* recorder) {
  return std::make_unique<SubscriberDds>(options, hub, recorder);
}

SubscribeFn DdsSubscription(const TransportOptions& options) {
  return [options](Hub& hub, RunRecorder* recorder) {
    auto subscriber = MakeDdsDashboardSubscriber(options, hub, recorder);
    spdlog::info("dashboard: subscribed to DDS domain {}", options.domain_id);
    return subscriber;
  };
}

}  // namespace wingman::dashboard
