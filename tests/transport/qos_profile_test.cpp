// Fast DDS 2.9 silently drops a whole XML profile that contains an element it does not know, and
// the default QoS ignores the XML until load_profiles(): check that every value really applies.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "transport/transport_dds.h"

namespace wingman::transport {
namespace {

TransportOptions TestOptions(uint32_t domain) {
  TransportOptions o;
  o.domain_id = domain;
  return o;
}

TEST(QosProfiles, DeployProfilesReallyApply) {
  const AppliedQos q = InspectQosProfiles(TestOptions(151));
  EXPECT_TRUE(q.shm_transport);
  EXPECT_FALSE(q.builtin_transports);
  EXPECT_EQ(q.shm_segment_size, 1u * 1024 * 1024);
  EXPECT_EQ(q.shm_port_queue_capacity, 8192u);
  EXPECT_EQ(q.worker_shm_segment_size, 1u * 1024 * 1024);  // wingman_shm_worker_transport
  // A frozen port owner is not declared dead within seconds (deploy/qos/wingman.xml).
  EXPECT_EQ(q.shm_healthy_check_timeout_ms, 10000u);
  EXPECT_EQ(q.worker_shm_healthy_check_timeout_ms, 10000u);
  EXPECT_TRUE(q.transitions_reliable);
  EXPECT_TRUE(q.transitions_keep_all);
  EXPECT_TRUE(q.transitions_writer_dynamic_reusable);
  EXPECT_TRUE(q.transitions_reader_dynamic);
  EXPECT_TRUE(q.segments_transient_local);
  EXPECT_TRUE(q.segments_reader_dynamic);
  EXPECT_DOUBLE_EQ(q.transitions_heartbeat_s, 0.010);
  EXPECT_EQ(q.transitions_writer_max_samples, 16);
  EXPECT_EQ(q.transitions_reader_max_samples, 256);
  EXPECT_TRUE(q.weights_reliable);
  EXPECT_TRUE(q.weights_transient_local);
  EXPECT_TRUE(q.weights_keep_last_1);
  EXPECT_TRUE(q.weights_reader_transient_local);
  EXPECT_TRUE(q.discovery_client);
}

TEST(QosProfiles, DefaultFileIsTheDeployOne) {
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE")) {
    EXPECT_EQ(ResolveQosFile(TransportOptions{}), env);
  } else {
    EXPECT_EQ(std::filesystem::path(ResolveQosFile(TransportOptions{})).filename(), "wingman.xml");
    EXPECT_TRUE(std::filesystem::exists(ResolveQosFile(TransportOptions{})));
  }
}

TEST(QosProfiles, AProfileWithAnUnknownElementIsAnErrorNotASilentDefault) {
  const auto file = std::filesystem::temp_directory_path() / "wingman_bad_qos_test.xml";
  {
    std::ofstream out(file);
    out << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="wingman_bad_profile"><rtps><no_such_element>1</no_such_element></rtps></participant>
</profiles></dds>)";
  }
  TransportOptions o = TestOptions(152);
  o.qos_file = file.string();
  o.worker_participant_profile = "wingman_bad_profile";
  try {
    (void)MakeDdsWorkerTransport(o, "run");
    ADD_FAILURE() << "a participant was made from a broken profile";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("wingman_bad"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(QosProfiles, MissingProfileFileIsAClearError) {
  TransportOptions o = TestOptions(153);
  o.qos_file = "/nonexistent/wingman.xml";
  try {
    (void)MakeDdsWorkerTransport(o, "run");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/wingman.xml"), std::string::npos);
  }
}

}  // namespace
}  // namespace wingman::transport
