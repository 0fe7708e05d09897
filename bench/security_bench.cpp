// The throughput cost of DDS-Security (Fast DDS 2.9.1: PKI-DH, Access-Permissions, AES-GCM-GMAC
// with the governance of deploy/security/make-credentials: discovery, liveliness, metadata and data
// of every wingman/* topic encrypted) on the transitions path: one worker-shaped writer, one
// learner-shaped reader, TransitionBatch samples of 64 transitions, RELIABLE + KEEP_ALL with a
// bounded history (the writer blocks rather than drops); no security vs three protection levels,
// over Wingman's wingman_shm participant profile (deploy/qos/wingman.xml: tuned shared memory + UDP,
// one host) and over UDP only (as across hosts). Endpoint QoS is set here.
//
// Each iteration writes kBatches samples and waits until the reader has taken all of them, so the
// rate counts delivered transitions; `lost` counts samples written but never received.
//   build/bench/wingman_bench_security [--benchmark_format=json]     (bench/suites/security)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "tests/security/dds_harness_dds.h"
#include "wingmanPubSubTypes.h"

namespace {

namespace fs = std::filesystem;
using namespace wingman::security_test;  // NOLINT: benchmark translation unit
using wingman::idl::TransitionBatch;
using wingman::idl::TransitionBatchPubSubType;

constexpr uint32_t kObsDim = 32;   // floats per observation
constexpr uint32_t kCount = 64;    // transitions per sample (about 17 KB)
constexpr int kBatches = 2000;     // samples per benchmark iteration
constexpr int kHistory = 256;      // writer history bound (KEEP_ALL, blocking)

// deploy/security/make-credentials and Wingman's QoS profiles, found from this file's place.
const fs::path kRepository = fs::path(__FILE__).parent_path().parent_path();
const fs::path kMakeCredentials = kRepository / "deploy/security/make-credentials";
const fs::path kQosFile = kRepository / "deploy/qos/wingman.xml";

// The protection levels compared: governance of the wingman/* topics (make-credentials options).
struct Protection {
  const char* name;
  const char* make_credentials_args;
};
constexpr Protection kProtections[] = {
    {"none (no security)", nullptr},
    {"default: metadata+data ENCRYPT", ""},
    {"data ENCRYPT, metadata NONE", "--metadata-protection NONE"},
    {"authentication + access control only", "--metadata-protection NONE --data-protection NONE"},
};

// Credentials made once per process and protection level into a temporary folder.
std::string Credentials(int level) {
  static std::map<int, std::string> dirs;
  auto it = dirs.find(level);
  if (it != dirs.end()) return it->second;
  const fs::path d = fs::temp_directory_path() /
                     ("wingman-bench-creds-" + std::to_string(getpid()) + "-" + std::to_string(level));
  const std::string cmd = kMakeCredentials.string() + " --out " + d.string() + " --force " +
                          kProtections[level].make_credentials_args + " >/dev/null";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("make-credentials failed: " + cmd);
  dirs[level] = d.string();
  return d.string();
}

void RemoveCredentials() {
  for (int level = 1; level < 4; ++level) {
    fs::remove_all(fs::temp_directory_path() / ("wingman-bench-creds-" + std::to_string(getpid()) +
                                                "-" + std::to_string(level)));
  }
}

fdds::DataWriterQos ThroughputWriterQos() {
  fdds::DataWriterQos qos = WriterQos(kHistory);
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  qos.resource_limits().max_samples = kHistory;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = kHistory;
  qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 10000000);
  return qos;
}

fdds::DataReaderQos ThroughputReaderQos() {
  fdds::DataReaderQos qos = ReaderQos(kHistory);
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  qos.resource_limits().max_samples = 4 * kHistory;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = 4 * kHistory;
  return qos;
}

TransitionBatch MakeBatch() {
  TransitionBatch b;
  b.run_id("bench");
  b.worker_id(1);
  b.obs_dim(kObsDim);
  b.count(kCount);
  b.obs(std::vector<float>(kCount * kObsDim, 0.5f));
  b.next_obs(std::vector<float>(kCount * kObsDim, 0.25f));
  b.actions(std::vector<int32_t>(kCount, 3));
  b.rewards(std::vector<float>(kCount, -0.01f));
  b.terminal(std::vector<uint8_t>(kCount, 0));
  b.truncated(std::vector<uint8_t>(kCount, 0));
  return b;
}

// args: {protection level (index in kProtections), udp_only 0/1}
void BM_Transitions(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const bool udp = state.range(1) != 0;
  state.SetLabel(kProtections[level].name);
  ParticipantOptions writer_o, reader_o;
  writer_o.domain_id = reader_o.domain_id = 220 + static_cast<uint32_t>(level * 2 + state.range(1));
  // One host: Wingman's own wingman_shm profile (tuned shared memory + UDP). Across hosts: UDP only,
  // set in code (the builtin UDPv4 descriptor, multicast discovery on loopback).
  if (udp) {
    writer_o.udp_only = reader_o.udp_only = true;
  } else {
    writer_o.profile = reader_o.profile = "wingman_shm";
  }
  if (level > 0) {
    writer_o.credentials = reader_o.credentials = Credentials(level);
    writer_o.role = "worker";
    reader_o.role = "learner";
  }
  Participant worker(writer_o);
  Participant learner(reader_o);
  auto reader = Reader<TransitionBatch, TransitionBatchPubSubType>::TryCreateWithQos(
      learner, kTransitionsTopic, ThroughputReaderQos());
  if (!reader) {
    state.SkipWithError("create_datareader failed");
    return;
  }
  fdds::Publisher* publisher = worker.get()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriter* writer = publisher->create_datawriter(
      worker.topic<TransitionBatchPubSubType>(kTransitionsTopic), ThroughputWriterQos());
  if (writer == nullptr) {
    state.SkipWithError("create_datawriter failed");
    return;
  }
  if (!WaitFor([&] { return reader->matched() == 1; }, 20)) {
    state.SkipWithError("writer and reader never matched");
    return;
  }
  TransitionBatch batch = MakeBatch();
  uint64_t written = 0, failed = 0;
  for (auto _ : state) {
    const uint64_t target = reader->received() + kBatches;
    for (int i = 0; i < kBatches; ++i) {
      batch.sequence_number(++written);
      if (!writer->write(&batch)) ++failed;
    }
    if (!WaitFor([&] { return reader->received() + failed >= target; }, 30)) {
      state.SkipWithError("the reader did not receive every sample within 30 s");
      break;
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kBatches * kCount);
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kBatches, benchmark::Counter::kIsRate);
  state.counters["transitions_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kBatches * kCount, benchmark::Counter::kIsRate);
  state.counters["lost"] = static_cast<double>(written - reader->received());
  state.counters["write_failures"] = static_cast<double>(failed);
  state.counters["sample_bytes"] = 2.0 * kCount * kObsDim * 4 + kCount * (4 + 4 + 2);
  publisher->delete_contained_entities();
  worker.get()->delete_publisher(publisher);
}

BENCHMARK(BM_Transitions)
    ->ArgNames({"protection", "udp"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

int main(int argc, char** argv) {
  // Writer and reader share this process; Wingman's workers and learner do not. Fast DDS delivers
  // intra-process samples without any transport, but never for secured participants, so with it on
  // the comparison would be transport-less vs transport. Off: both go through the transports.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(kQosFile.string()) !=
      ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "cannot load %s\n", kQosFile.c_str());
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  RemoveCredentials();
  return 0;
}
