#include "transport/participant_dds.h"

#include <algorithm>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

#ifndef WINGMAN_DEFAULT_QOS_FILE
#error "WINGMAN_DEFAULT_QOS_FILE must name deploy/qos/wingman.xml"
#endif

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

std::string ResolveQosFile(const TransportOptions& options) {
  if (!options.qos_file.empty()) return options.qos_file;
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env && *env) return env;
  return WINGMAN_DEFAULT_QOS_FILE;
}

void LoadQosProfiles(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  if (loaded.count(file)) return;
  auto* factory = dds::DomainParticipantFactory::get_instance();
  // Loads $FASTRTPS_DEFAULT_PROFILES_FILE if set; without this call the default participant QoS
  // ignores the XML.
  factory->load_profiles();
  const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (!(env && std::filesystem::path(env) == std::filesystem::path(file))) {
    if (!std::filesystem::exists(file)) {
      throw std::runtime_error("Fast DDS QoS profile file '" + file + "' does not exist");
    }
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS rejected the QoS profile file '" + file + "'");
    }
  }
  loaded.insert(file);
}

std::string RunPartition(const std::string& run_id) {
  if (run_id.empty() || run_id.find_first_of("*?[]\\") != std::string::npos) {
    throw std::invalid_argument("DDS: run id '" + run_id +
                                "' cannot name a partition (empty, or one of * ? [ ] \\ in it)");
  }
  return "wingman-run-" + run_id;
}

SourceId SourceOf(const dds::SampleInfo& info) {
  SourceId id;
  const auto& prefix = info.sample_identity.writer_guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), id.begin());
  return id;
}

ParticipantDds::ParticipantDds(const TransportOptions& options, const std::string& profile,
                               const std::string& partition) {
  const std::string file = ResolveQosFile(options);
  LoadQosProfiles(file);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (options.participant_id < 0) {
    participant_ = factory->create_participant_with_profile(options.domain_id, profile);
  } else {
    // The id is this process's identity, not QoS: the profile's QoS with only the id replaced.
    const int64_t last_port =
        7400 + 250 * int64_t{options.domain_id} + 11 + 2 * int64_t{options.participant_id};
    if (last_port > 65535) {
      throw std::runtime_error(
          "DDS: transport.participant_id = " + std::to_string(options.participant_id) +
          " on domain " + std::to_string(options.domain_id) + " needs port " +
          std::to_string(last_port) + " (> 65535)");
    }
    dds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS: no participant profile '" + profile + "' in '" + file + "'");
    }
    qos.wire_protocol().participant_id = options.participant_id;
    participant_ = factory->create_participant(options.domain_id, qos);
  }
  if (!participant_) {
    throw std::runtime_error("DDS: cannot create a participant on domain " +
                             std::to_string(options.domain_id) + " with profile '" + profile +
                             "' of '" + file +
                             "' (missing profile, or an element Fast DDS does not know)");
  }
  dds::PublisherQos publisher_qos = dds::PUBLISHER_QOS_DEFAULT;
  publisher_qos.partition().push_back(partition.c_str());
  dds::SubscriberQos subscriber_qos = dds::SUBSCRIBER_QOS_DEFAULT;
  subscriber_qos.partition().push_back(partition.c_str());
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("DDS: cannot create the publisher or subscriber");
  }
}

ParticipantDds::~ParticipantDds() {
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic* ParticipantDds::MakeTopic(const char* name, dds::TypeSupport type) {
  // fastddsgen made our types without TypeObjects (no -typeobject), so endpoints match by type
  // name; asking to fill in type information would only build Fast DDS's TypeObjectFactory, about
  // 400 KB of built-in type objects in every process.
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(false);
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(std::string("DDS: cannot register type ") + type.get_type_name());
  }
  dds::Topic* topic =
      participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (!topic) throw std::runtime_error(std::string("DDS: cannot create topic ") + name);
  return topic;
}

dds::DataWriter* ParticipantDds::MakeWriter(dds::Topic* topic, const char* profile) {
  dds::DataWriter* writer = publisher_->create_datawriter_with_profile(topic, profile);
  if (!writer) {
    throw std::runtime_error(std::string("DDS: cannot create a writer on ") + topic->get_name() +
                             " with profile '" + profile + "' (missing or invalid profile)");
  }
  return writer;
}

dds::DataReader* ParticipantDds::MakeReader(dds::Topic* topic, const char* profile) {
  dds::DataReader* reader = subscriber_->create_datareader_with_profile(topic, profile);
  if (!reader) {
    throw std::runtime_error(std::string("DDS: cannot create a reader on ") + topic->get_name() +
                             " with profile '" + profile + "' (missing or invalid profile)");
  }
  return reader;
}

}  // namespace wingman::transport
