// Reads back the QoS that deploy/qos/wingman.xml really produced on live entities, so that a test
// catches a profile Fast DDS 2.9 dropped silently (an element it does not know).
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "transport/participant_dds.h"
#include "transport/transport_dds.h"
#include "wingmanPubSubTypes.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

namespace {
double Seconds(const eprosima::fastrtps::Duration_t& d) { return d.seconds + d.nanosec * 1e-9; }
}  // namespace

AppliedQos InspectQosProfiles(const TransportOptions& options) {
  AppliedQos q;
  {
    ParticipantDds p(options, "wingman_shm");
    const dds::DomainParticipantQos pq = p.participant()->get_qos();
    q.builtin_transports = pq.transport().use_builtin_transports;
    for (const auto& t : pq.transport().user_transports) {
      if (auto s =
              std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) {
        q.shm_transport = true;
        q.shm_segment_size = s->segment_size();
        q.shm_port_queue_capacity = s->port_queue_capacity();
        q.shm_healthy_check_timeout_ms = s->healthy_check_timeout_ms();
      }
    }
    auto* transitions =
        p.MakeTopic(kTransitionsTopic, dds::TypeSupport(new idl::TransitionBatchPubSubType()));
    auto* weights = p.MakeTopic(kWeightsTopic, dds::TypeSupport(new idl::WeightsPubSubType()));
    const dds::DataWriterQos tw =
        p.MakeWriter(transitions, "wingman_transitions_writer")->get_qos();
    const dds::DataReaderQos tr =
        p.MakeReader(transitions, "wingman_transitions_reader")->get_qos();
    q.transitions_reliable = tw.reliability().kind == dds::RELIABLE_RELIABILITY_QOS &&
                             tr.reliability().kind == dds::RELIABLE_RELIABILITY_QOS;
    q.transitions_keep_all = tw.history().kind == dds::KEEP_ALL_HISTORY_QOS &&
                             tr.history().kind == dds::KEEP_ALL_HISTORY_QOS;
    q.transitions_writer_dynamic_reusable =
        tw.endpoint().history_memory_policy ==
        eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    q.transitions_reader_dynamic =
        tr.endpoint().history_memory_policy == eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    q.transitions_heartbeat_s = Seconds(tw.reliable_writer_qos().times.heartbeatPeriod);
    q.transitions_writer_max_samples = tw.resource_limits().max_samples;
    q.transitions_reader_max_samples = tr.resource_limits().max_samples;
    auto* segments =
        p.MakeTopic(kSegmentsTopic, dds::TypeSupport(new idl::RolloutSegmentPubSubType()));
    const dds::DataWriterQos sw = p.MakeWriter(segments, "wingman_segments_writer")->get_qos();
    const dds::DataReaderQos sr = p.MakeReader(segments, "wingman_segments_reader")->get_qos();
    q.segments_transient_local = sw.durability().kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS &&
                                 sr.durability().kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.segments_reader_dynamic =
        sr.endpoint().history_memory_policy == eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    const dds::DataWriterQos ww = p.MakeWriter(weights, "wingman_weights_writer")->get_qos();
    const dds::DataReaderQos wr = p.MakeReader(weights, "wingman_weights_reader")->get_qos();
    q.weights_reliable = ww.reliability().kind == dds::RELIABLE_RELIABILITY_QOS;
    q.weights_transient_local = ww.durability().kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.weights_keep_last_1 =
        ww.history().kind == dds::KEEP_LAST_HISTORY_QOS && ww.history().depth == 1;
    q.weights_reader_transient_local = wr.durability().kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  }
  {
    ParticipantDds p(options, "wingman_discovery_client");
    q.discovery_client =
        p.participant()->get_qos().wire_protocol().builtin.discovery_config.discoveryProtocol ==
        eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  }
  {
    ParticipantDds p(options, "wingman_shm_worker");
    for (const auto& t : p.participant()->get_qos().transport().user_transports) {
      if (auto s =
              std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) {
        q.worker_shm_segment_size = s->segment_size();
        q.worker_shm_healthy_check_timeout_ms = s->healthy_check_timeout_ms();
      }
    }
  }
  return q;
}

}  // namespace wingman::transport
