// Small RAII Fast DDS pieces for the security and multi-host tests, the probe program and the
// security benchmark: a participant (optionally secured with transport/security_dds.h, optionally
// UDP-only with unicast peers or a Discovery Server), and a typed writer and reader that count what
// they match and receive. QoS is set here, in one place, because these programs must run without
// the deploy/qos profiles (they test the security layer, not the profiles).
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "transport/security_dds.h"

namespace wingman::security_test {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

// The Wingman topic names (those of transport/participant_dds.h and deploy/security/make-credentials).
inline constexpr char kTransitionsTopic[] = "wingman/transitions";
inline constexpr char kWeightsTopic[] = "wingman/weights";
inline constexpr char kEpisodesTopic[] = "wingman/episodes";
inline constexpr char kStatusTopic[] = "wingman/worker_status";
inline constexpr char kMetricsTopic[] = "wingman/learner_metrics";

struct ParticipantOptions {
  uint32_t domain_id = 0;
  std::string credentials;  // make-credentials folder; empty: an unsecured participant
  std::string role;         // learner | worker | dashboard (with credentials)
  bool udp_only = false;    // no shared memory: hosts in network namespaces share /dev/shm
  std::vector<std::string> peers;  // IPv4 unicast initial peers (UDP-only discovery)
  std::string discovery_server;    // "IP:PORT": a client of `fastdds discovery`
  // The server's GUID prefix: that of `fastdds discovery -i 0` by default (-i N: byte 2 is N).
  std::string discovery_server_prefix = "44.53.00.5f.45.50.52.4f.53.49.4d.41";
  double lease_s = 0;              // participant lease duration (0: Fast DDS default, 20 s)
  std::string profile;             // start from this participant profile of the loaded XML files
  std::string partition;           // of its publishers and subscribers (empty: the default one)
};

// Polls `done` every 10 ms until it holds or `timeout_s` passes; returns the last value.
inline bool WaitFor(const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class Participant : public fdds::DomainParticipantListener {
 public:
  explicit Participant(const ParticipantOptions& o) : partition_(o.partition) {
    fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (!o.profile.empty() &&
        factory->get_participant_qos_from_profile(o.profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("no participant profile '" + o.profile + "' in the loaded XML");
    }
    qos.name("wingman-" + (o.role.empty() ? std::string("plain") : o.role));
    if (!o.credentials.empty()) transport::EnableSecurity(qos, o.credentials, o.role);
    auto& builtin = qos.wire_protocol().builtin;
    if (o.lease_s > 0) {
      builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(o.lease_s);
      builtin.discovery_config.leaseDuration_announcementperiod =
          eprosima::fastrtps::Duration_t(o.lease_s / 3);
    }
    if (o.udp_only || !o.peers.empty() || !o.discovery_server.empty()) {
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
    for (const auto& peer : o.peers) {
      rtps::Locator_t locator;
      rtps::IPLocator::setIPv4(locator, peer);
      locator.port = 0;  // 0: the well-known ports of every participant id
      builtin.initialPeersList.push_back(locator);
    }
    if (!o.discovery_server.empty()) {
      AddDiscoveryServer(qos, o.discovery_server, o.discovery_server_prefix);
    }
    participant_ = factory->create_participant(o.domain_id, qos, this, fdds::StatusMask::none());
    if (participant_ == nullptr) {
      throw std::runtime_error("create_participant failed (domain " + std::to_string(o.domain_id) +
                               ", role '" + o.role + "', credentials '" + o.credentials + "')");
    }
  }
  ~Participant() override {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::DomainParticipant* get() const { return participant_; }
  const std::string& partition() const { return partition_; }

  // The topic `name` of type T (T is the generated PubSubType); created once.
  template <class PubSubT>
  fdds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new PubSubT());
    type.register_type(participant_);
    fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("create_topic failed: " + name);
    topics_[name] = t;
    return t;
  }

  // Remote participants this one authenticated / refused (DDS-Security handshake outcomes).
  int authorized() const { return authorized_; }
  int unauthorized() const { return unauthorized_; }

  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
      ++authorized_;
    } else {
      ++unauthorized_;
    }
  }

 private:
  const std::string partition_;
  static void AddDiscoveryServer(fdds::DomainParticipantQos& qos, const std::string& address,
                                 const std::string& prefix) {
    const auto colon = address.find(':');
    if (colon == std::string::npos) {
      throw std::invalid_argument("discovery server '" + address + "' is not IP:PORT");
    }
    rtps::RemoteServerAttributes server;
    if (!server.ReadguidPrefix(prefix.c_str())) {
      throw std::invalid_argument("discovery server GUID prefix '" + prefix + "' is not 12 hex bytes");
    }
    rtps::Locator_t locator;
    rtps::IPLocator::setIPv4(locator, address.substr(0, colon));
    locator.port = static_cast<uint32_t>(std::stoul(address.substr(colon + 1)));
    server.metatrafficUnicastLocatorList.push_back(locator);
    auto& builtin = qos.wire_protocol().builtin;
    builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
    builtin.discovery_config.discoveryServer_client_syncperiod =
        eprosima::fastrtps::Duration_t(0, 250000000);
  }

  fdds::DomainParticipant* participant_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, fdds::Topic*> topics_;
  std::atomic<int> authorized_{0};
  std::atomic<int> unauthorized_{0};
};

// RELIABLE, KEEP_LAST `depth`, VOLATILE: enough for the tests, and the same for every program.
inline fdds::DataWriterQos WriterQos(int depth) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return qos;
}
inline fdds::DataReaderQos ReaderQos(int depth) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return qos;
}

template <class T, class PubSubT>
class Writer : public fdds::DataWriterListener {
 public:
  // nullptr when Fast DDS refuses the writer (e.g. the permissions deny publishing the topic).
  static std::unique_ptr<Writer> TryCreate(Participant& p, const std::string& topic, int depth = 64) {
    std::unique_ptr<Writer> w(new Writer(p));
    fdds::PublisherQos pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
    if (!p.partition().empty()) pub_qos.partition().push_back(p.partition().c_str());
    w->publisher_ = p.get()->create_publisher(pub_qos);
    if (w->publisher_ == nullptr) return nullptr;
    w->writer_ = w->publisher_->create_datawriter(p.topic<PubSubT>(topic), WriterQos(depth), w.get());
    if (w->writer_ == nullptr) return nullptr;
    return w;
  }
  static std::unique_ptr<Writer> Create(Participant& p, const std::string& topic, int depth = 64) {
    auto w = TryCreate(p, topic, depth);
    if (!w) throw std::runtime_error("create_datawriter failed on topic " + topic);
    return w;
  }
  ~Writer() override {
    if (publisher_ != nullptr) {
      publisher_->delete_contained_entities();
      participant_.get()->delete_publisher(publisher_);
    }
  }
  bool Write(T& sample) { return writer_->write(&sample); }
  int matched() const { return matched_; }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_ = s.current_count;
  }

 private:
  explicit Writer(Participant& p) : participant_(p) {}
  Participant& participant_;
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
};

template <class T, class PubSubT>
class Reader : public fdds::DataReaderListener {
 public:
  using Callback = std::function<void(const T&)>;
  static std::unique_ptr<Reader> TryCreate(Participant& p, const std::string& topic,
                                           Callback on_sample = {}, int depth = 64) {
    return TryCreateWithQos(p, topic, ReaderQos(depth), std::move(on_sample));
  }
  static std::unique_ptr<Reader> TryCreateWithQos(Participant& p, const std::string& topic,
                                                  const fdds::DataReaderQos& qos,
                                                  Callback on_sample = {}) {
    std::unique_ptr<Reader> r(new Reader(p, std::move(on_sample)));
    fdds::SubscriberQos sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
    if (!p.partition().empty()) sub_qos.partition().push_back(p.partition().c_str());
    r->subscriber_ = p.get()->create_subscriber(sub_qos);
    if (r->subscriber_ == nullptr) return nullptr;
    r->reader_ = r->subscriber_->create_datareader(p.topic<PubSubT>(topic), qos, r.get());
    if (r->reader_ == nullptr) return nullptr;
    return r;
  }
  static std::unique_ptr<Reader> Create(Participant& p, const std::string& topic,
                                        Callback on_sample = {}, int depth = 64) {
    auto r = TryCreate(p, topic, std::move(on_sample), depth);
    if (!r) throw std::runtime_error("create_datareader failed on topic " + topic);
    return r;
  }
  ~Reader() override {
    if (subscriber_ != nullptr) {
      subscriber_->delete_contained_entities();
      participant_.get()->delete_subscriber(subscriber_);
    }
  }
  uint64_t received() const { return received_; }
  int matched() const { return matched_; }

  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
  }
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++received_;
      if (on_sample_) on_sample_(sample_);
    }
  }

 private:
  Reader(Participant& p, Callback cb) : participant_(p), on_sample_(std::move(cb)) {}
  Participant& participant_;
  Callback on_sample_;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  T sample_;
  std::atomic<uint64_t> received_{0};
  std::atomic<int> matched_{0};
};

}  // namespace wingman::security_test
