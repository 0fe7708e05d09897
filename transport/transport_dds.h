// The DDS transport, seen from outside the *_dds.cpp files: factories returning the DDS-free
// interfaces of transport.h, and an inspection of the QoS the XML profiles really apply.
// This header itself includes no Fast DDS header.
#pragma once

#include <memory>
#include <string>

#include "transport/transport.h"

namespace wingman::transport {

// The Fast DDS profile file used for `options`: transport.qos_file, else
// $FASTRTPS_DEFAULT_PROFILES_FILE, else the repository's deploy/qos/wingman.xml.
std::string ResolveQosFile(const TransportOptions& options);

// One participant per call (a process normally makes one). Throw std::runtime_error with what
// failed (profile file, profile, entity).
std::unique_ptr<WorkerTransport> MakeDdsWorkerTransport(const TransportOptions& options,
                                                        const std::string& run_id);
std::unique_ptr<LearnerTransport> MakeDdsLearnerTransport(const TransportOptions& options,
                                                          const std::string& run_id,
                                                          TransitionSpec spec);

// The QoS that the profiles produced on real entities (read back with get_qos()).
struct AppliedQos {
  bool shm_transport = false;  // the participant uses the profile's SHM descriptor
  uint32_t shm_segment_size = 0;
  uint32_t shm_port_queue_capacity = 0;
  uint32_t worker_shm_segment_size = 0;  // the wingman_shm_worker profile's segment
  uint32_t shm_healthy_check_timeout_ms = 0;         // when a port's listener counts as dead
  uint32_t worker_shm_healthy_check_timeout_ms = 0;  // the same, wingman_shm_worker
  bool builtin_transports = true;
  bool transitions_reliable = false;
  bool transitions_keep_all = false;
  bool transitions_writer_dynamic_reusable = false;  // reuses its payloads (throughput)
  bool transitions_reader_dynamic = false;  // frees each payload once taken (hostile sizes)
  bool segments_transient_local = false;    // writer and reader: a restarted learner gets them
  bool segments_reader_dynamic = false;
  double transitions_heartbeat_s = 0;
  int32_t transitions_writer_max_samples = 0;
  int32_t transitions_reader_max_samples = 0;
  bool weights_reliable = false;
  bool weights_transient_local = false;
  bool weights_keep_last_1 = false;
  bool weights_reader_transient_local = false;
  bool discovery_client =
      false;  // the wingman_discovery_client profile is a Discovery Server client
};
AppliedQos InspectQosProfiles(const TransportOptions& options);

}  // namespace wingman::transport
