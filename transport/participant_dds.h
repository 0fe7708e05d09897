// One DDS participant with its publisher and subscriber, made from the XML profiles (QoS never
// set in code). Every step is checked and throws with what failed; teardown deletes everything
// the participant contains. The worker and learner roles (worker_dds.cpp, learner_dds.cpp) own one.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <string>

#include "transport/learner_inbox.h"
#include "transport/transport.h"

namespace wingman::transport {

// Topic names of a Wingman run (one DDS domain per run or per test).
inline constexpr const char* kTransitionsTopic = "wingman/transitions";
inline constexpr const char* kSegmentsTopic = "wingman/rollouts";  // as deploy/security grants
inline constexpr const char* kWeightsTopic = "wingman/weights";
inline constexpr const char* kEpisodesTopic = "wingman/episodes";
inline constexpr const char* kStatusTopic = "wingman/worker_status";
inline constexpr const char* kMetricsTopic = "wingman/learner_metrics";

// The DDS partition of a run: every writer and reader of a run is in it, so that DDS matches only
// the endpoints of the same run and never delivers (or even sends) another run's samples. Throws
// std::invalid_argument for an empty run id or one with a partition wildcard (* ? [ ] \).
std::string RunPartition(const std::string& run_id);
// Every partition: a passive observer of all runs on the domain (the dashboard).
inline constexpr const char* kAllRunsPartition = "*";

// Who wrote a sample: the GUID prefix of the writing participant, from the RTPS header (never
// from the payload).
SourceId SourceOf(const eprosima::fastdds::dds::SampleInfo& info);

// Loads `file` into the participant factory once per process; throws if Fast DDS rejects it.
void LoadQosProfiles(const std::string& file);

class ParticipantDds {
 public:
  // `profile`: the participant profile to use (options.participant_profile or
  // options.worker_participant_profile). `partition`: of its publisher and subscriber (the run's,
  // RunPartition; the partition is the run's identity, not QoS, so it is set here and not in
  // the XML profiles).
  ParticipantDds(const TransportOptions& options, const std::string& profile,
                 const std::string& partition = kAllRunsPartition);
  ~ParticipantDds();
  ParticipantDds(const ParticipantDds&) = delete;
  ParticipantDds& operator=(const ParticipantDds&) = delete;

  // Registers the type of `type` (once) and creates the topic.
  eprosima::fastdds::dds::Topic* MakeTopic(const char* name,
                                           eprosima::fastdds::dds::TypeSupport type);
  // Writers and readers come from named XML profiles; a missing profile throws (Fast DDS 2.9 drops
  // a profile silently when it contains an element it does not know).
  eprosima::fastdds::dds::DataWriter* MakeWriter(eprosima::fastdds::dds::Topic* topic,
                                                 const char* profile);
  eprosima::fastdds::dds::DataReader* MakeReader(eprosima::fastdds::dds::Topic* topic,
                                                 const char* profile);

  eprosima::fastdds::dds::DomainParticipant* participant() { return participant_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
};

}  // namespace wingman::transport
