// wingman_dds_probe: a learner-shaped and a worker-shaped Fast DDS process on the Wingman topics,
// for the multi-host (network namespace) test and for trying a deployment's network and security
// before starting a real run. It is not the training system: the worker publishes synthetic
// transition batches and heartbeats, the learner counts them and publishes versioned weights.
//
//   wingman_dds_probe learner [common options] [--lost-after S]
//   wingman_dds_probe worker --id I [common options]
//   common: --domain D  --duration S  --creds DIR  --udp  --peers IP[,IP...]  --ds IP:PORT
//           --ds-prefix GUIDPREFIX (of a server started with -i N, N > 0)  --lease S
//
// Output: one JSON object per line on stdout, e.g.
//   {"t":1.2,"event":"alive","worker":1}          first heartbeat of worker 1
//   {"t":9.8,"event":"lost","worker":1}           no heartbeat for --lost-after seconds
//   {"t":15.1,"event":"back","worker":1}          heartbeats again
//   {"t":2.0,"event":"stats","workers":{"1":{"transitions":640,"alive":true}},"weights_matched":2}
//   {"t":2.0,"event":"weights","version":7}       (worker) newest weights version seen
// Exit status 0 at the end of --duration or on SIGINT/SIGTERM, 2 on bad arguments.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>

#include "tests/security/dds_harness_dds.h"
#include "wingmanPubSubTypes.h"

namespace {

using namespace wingman::security_test;  // NOLINT: a small program, not a header
using wingman::idl::TransitionBatch;
using wingman::idl::TransitionBatchPubSubType;
using wingman::idl::Weights;
using wingman::idl::WeightsPubSubType;
using wingman::idl::WorkerStatus;
using wingman::idl::WorkerStatusPubSubType;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Args {
  std::string mode;
  ParticipantOptions participant;
  uint32_t id = 0;
  double duration_s = 3600;
  double lost_after_s = 1.5;
};

[[noreturn]] void Usage(const std::string& problem) {
  std::cerr << "wingman_dds_probe: " << problem
            << "\nusage: wingman_dds_probe learner|worker [--id I] [--domain D] [--duration S] "
               "[--creds DIR] [--udp] [--peers IP,IP] [--ds IP:PORT] [--ds-prefix P] [--lease S] "
               "[--lost-after S]\n";
  std::exit(2);
}

double ParseNumber(const std::string& flag, const std::string& text) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && v >= 0) return v;
  } catch (const std::exception&) {
  }
  Usage(flag + " expects a non-negative number, got '" + text + "'");
}

Args Parse(int argc, char** argv) {
  if (argc < 2) Usage("missing mode");
  Args a;
  a.mode = argv[1];
  if (a.mode != "learner" && a.mode != "worker") Usage("unknown mode '" + a.mode + "'");
  for (int i = 2; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--id") a.id = static_cast<uint32_t>(ParseNumber(flag, value()));
    else if (flag == "--domain") a.participant.domain_id = static_cast<uint32_t>(ParseNumber(flag, value()));
    else if (flag == "--duration") a.duration_s = ParseNumber(flag, value());
    else if (flag == "--lost-after") a.lost_after_s = ParseNumber(flag, value());
    else if (flag == "--lease") a.participant.lease_s = ParseNumber(flag, value());
    else if (flag == "--creds") a.participant.credentials = value();
    else if (flag == "--udp") a.participant.udp_only = true;
    else if (flag == "--ds") a.participant.discovery_server = value();
    else if (flag == "--ds-prefix") a.participant.discovery_server_prefix = value();
    else if (flag == "--peers") {
      std::stringstream list(value());
      for (std::string ip; std::getline(list, ip, ',');) a.participant.peers.push_back(ip);
    } else {
      Usage("unknown argument '" + flag + "'");
    }
  }
  if (a.participant.domain_id > 232) Usage("--domain must be at most 232");
  if (!a.participant.credentials.empty()) a.participant.role = a.mode;
  return a;
}

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void Emit(const std::string& line) {
  std::fputs((line + "\n").c_str(), stdout);
  std::fflush(stdout);
}

struct WorkerSeen {
  uint64_t transitions = 0;
  Clock::time_point last_heartbeat;
  bool alive = false;
};

int RunLearner(const Args& a) {
  const auto start = Clock::now();
  Participant participant(a.participant);
  std::mutex mutex;
  std::map<uint32_t, WorkerSeen> workers;
  auto status = Reader<WorkerStatus, WorkerStatusPubSubType>::Create(
      participant, kStatusTopic, [&](const WorkerStatus& s) {
        std::lock_guard<std::mutex> lock(mutex);
        workers[s.worker_id()].last_heartbeat = Clock::now();
      });
  auto batches = Reader<TransitionBatch, TransitionBatchPubSubType>::Create(
      participant, kTransitionsTopic, [&](const TransitionBatch& b) {
        std::lock_guard<std::mutex> lock(mutex);
        workers[b.worker_id()].transitions += b.count();
      });
  auto weights = Writer<Weights, WeightsPubSubType>::Create(participant, kWeightsTopic, 1);
  std::map<uint32_t, bool> ever_alive;
  uint64_t version = 0;
  auto next_stats = Clock::now();
  while (!g_stop && Seconds(start) < a.duration_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (auto& [id, w] : workers) {
        if (w.last_heartbeat.time_since_epoch().count() == 0) continue;
        const bool fresh =
            std::chrono::duration<double>(Clock::now() - w.last_heartbeat).count() < a.lost_after_s;
        if (fresh == w.alive) continue;
        w.alive = fresh;
        const char* event = !fresh ? "lost" : ever_alive[id] ? "back" : "alive";
        ever_alive[id] = true;
        Emit("{\"t\":" + std::to_string(Seconds(start)) + ",\"event\":\"" + event +
             "\",\"worker\":" + std::to_string(id) + "}");
      }
    }
    if (Clock::now() >= next_stats) {
      next_stats += std::chrono::milliseconds(500);
      Weights w;
      w.run_id("probe");
      w.version(++version);
      w.architecture("probe");
      w.params(std::vector<float>(1024, static_cast<float>(version)));
      weights->Write(w);
      std::lock_guard<std::mutex> lock(mutex);
      std::string line = "{\"t\":" + std::to_string(Seconds(start)) + ",\"event\":\"stats\",\"workers\":{";
      bool first = true;
      for (auto& [id, seen] : workers) {
        line += (first ? "\"" : ",\"") + std::to_string(id) + "\":{\"transitions\":" +
                std::to_string(seen.transitions) + ",\"alive\":" + (seen.alive ? "true" : "false") + "}";
        first = false;
      }
      Emit(line + "},\"weights_matched\":" + std::to_string(weights->matched()) + "}");
    }
  }
  return 0;
}

int RunWorker(const Args& a) {
  const auto start = Clock::now();
  Participant participant(a.participant);
  std::atomic<uint64_t> newest{0};
  auto weights = Reader<Weights, WeightsPubSubType>::Create(
      participant, kWeightsTopic, [&](const Weights& w) { newest = w.version(); }, 1);
  auto status = Writer<WorkerStatus, WorkerStatusPubSubType>::Create(participant, kStatusTopic, 1);
  auto batches = Writer<TransitionBatch, TransitionBatchPubSubType>::Create(
      participant, kTransitionsTopic, 64);
  constexpr uint32_t kObsDim = 16, kCount = 64;
  TransitionBatch b;
  b.run_id("probe");
  b.worker_id(a.id);
  b.obs_dim(kObsDim);
  b.count(kCount);
  b.obs(std::vector<float>(kCount * kObsDim, 0.5f));
  b.next_obs(std::vector<float>(kCount * kObsDim, 0.5f));
  b.actions(std::vector<int32_t>(kCount, 1));
  b.rewards(std::vector<float>(kCount, 0.0f));
  b.terminal(std::vector<uint8_t>(kCount, 0));
  b.truncated(std::vector<uint8_t>(kCount, 0));
  uint64_t seq = 0, reported = 0;
  auto next_report = Clock::now();
  while (!g_stop && Seconds(start) < a.duration_s) {
    WorkerStatus s;
    s.run_id("probe");
    s.worker_id(a.id);
    s.pid(static_cast<uint64_t>(getpid()));
    s.policy_version(newest);
    s.samples_sent(seq);
    status->Write(s);
    b.sequence_number(++seq);
    b.policy_version(newest);
    batches->Write(b);
    if (Clock::now() >= next_report) {
      next_report += std::chrono::seconds(1);
      if (newest != reported) {
        reported = newest;
        Emit("{\"t\":" + std::to_string(Seconds(start)) + ",\"event\":\"weights\",\"version\":" +
             std::to_string(reported) + "}");
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = Parse(argc, argv);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    return args.mode == "learner" ? RunLearner(args) : RunWorker(args);
  } catch (const std::exception& e) {
    std::cerr << "wingman_dds_probe: " << e.what() << "\n";
    return 1;
  }
}
