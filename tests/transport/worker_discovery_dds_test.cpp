// Workers learn of the learner and the dashboard, never of each other (deploy/qos/wingman.xml,
// participant profile wingman_shm_worker): a worker's participant listens for discovery only on its
// own unicast locator and announces itself to the multicast group that the learner and the
// dashboard (profile wingman_shm) listen on. With SIMPLE discovery on multicast every worker kept
// a proxy of every other worker's participant and endpoints, and mapped their shared-memory
// segments: its memory grew with N although workers never talk to each other.
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "tests/transport/wait_for.h"
#include "transport/participant_dds.h"
#include "transport/transport_dds.h"

namespace wingman::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using namespace std::chrono_literals;

using testing::WaitFor;

// The names of the participants a probe participant has discovered (and not lost since).
class DiscoveryLog final : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(dds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard lock(mutex_);
    const std::string name = info.info.m_participantName.to_string();
    if (info.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
      ++seen_[name];
    } else if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
               info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
      --seen_[name];
    }
  }
  int Count(const std::string& name) {
    std::lock_guard lock(mutex_);
    return seen_[name];
  }

 private:
  std::mutex mutex_;
  std::map<std::string, int> seen_;
};

// A bare participant of `profile` (the profile file the transports use), reporting to `log`.
class Probe {
 public:
  Probe(const TransportOptions& options, const std::string& profile, DiscoveryLog* log) {
    LoadQosProfiles(ResolveQosFile(options));
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant_with_profile(
        options.domain_id, profile, log, dds::StatusMask::none());
    if (!participant_) throw std::runtime_error("no participant of profile " + profile);
  }
  ~Probe() { dds::DomainParticipantFactory::get_instance()->delete_participant(participant_); }
  Probe(const Probe&) = delete;
  Probe& operator=(const Probe&) = delete;

 private:
  dds::DomainParticipant* participant_ = nullptr;
};

TransportOptions Options(uint32_t domain) {
  TransportOptions o;
  o.domain_id = domain;
  return o;
}

// The participant names of deploy/qos/wingman.xml.
constexpr const char* kLearnerName = "wingman";
constexpr const char* kWorkerName = "wingman_worker";

// The locators of the profile really apply (Fast DDS 2.9 drops a profile with an element it does
// not know; a dropped <builtin> would silently bring back discovery among all workers).
TEST(WorkerDiscovery, TheWorkerProfileLocatorsApply) {
  const TransportOptions t = Options(172);
  LoadQosProfiles(ResolveQosFile(t));
  dds::DomainParticipantQos qos;
  ASSERT_EQ(dds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                t.worker_participant_profile, qos),
            ReturnCode_t::RETCODE_OK);
  const auto& builtin = qos.wire_protocol().builtin;
  ASSERT_EQ(builtin.metatrafficUnicastLocatorList.size(), 1u);
  const rtps::Locator_t& unicast = *builtin.metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(unicast.kind, LOCATOR_KIND_UDPv4);
  EXPECT_TRUE(rtps::IPLocator::isLocal(unicast));
  ASSERT_EQ(builtin.metatrafficMulticastLocatorList.size(), 1u);
  EXPECT_TRUE(rtps::IPLocator::isMulticast(*builtin.metatrafficMulticastLocatorList.begin()));
  ASSERT_EQ(builtin.initialPeersList.size(), 1u);
  EXPECT_EQ(builtin.initialPeersList.begin()->port, 7399u);  // below every domain's ports
  // The samples keep the default (shared-memory) user locators.
  EXPECT_TRUE(qos.wire_protocol().default_unicast_locator_list.empty());
}

TEST(WorkerDiscovery, WorkersFindTheLearnerButNotEachOther) {
  const TransportOptions t = Options(171);
  DiscoveryLog worker_view, learner_view;
  Probe worker_probe(t, t.worker_participant_profile, &worker_view);
  auto learner = MakeDdsLearnerTransport(t, "run-disc", TransitionSpec{14, 5, 64});
  Probe learner_probe(t, t.participant_profile, &learner_view);  // as the dashboard
  auto w1 = MakeDdsWorkerTransport(t, "run-disc");
  auto w2 = MakeDdsWorkerTransport(t, "run-disc");
  // Both workers match the learner's readers (their transitions arrive).
  ASSERT_TRUE(WaitFor([&] { return w1->LearnerConnected() && w2->LearnerConnected(); }));
  // A learner-profile participant (the dashboard) sees the three worker participants and the
  // learner; the worker-profile probe sees the learner and that dashboard stand-in only.
  ASSERT_TRUE(WaitFor([&] { return learner_view.Count(kWorkerName) == 3; }));
  ASSERT_TRUE(WaitFor([&] { return worker_view.Count(kLearnerName) == 2; }));
  // Workers announce themselves again every few hundred ms at first: had one of those reached
  // the probe, it would have seen it by now.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(worker_view.Count(kWorkerName), 0);
  EXPECT_EQ(learner_view.Count(kWorkerName), 3);
}

}  // namespace
}  // namespace wingman::transport
