// The transport benchmark (issue 7). Two parts:
//   transport-only: N worker processes (fork, each its own DDS participant) step the DummyEnv with
//     random actions and publish 64-transition batches; the learner process receives, validates and
//     counts them without training. Measures transitions/s received, lost batches, RSS and threads
//     per worker, idle CPU.
//   scaling: `wingman learner` (DDQN, training) and N `wingman worker` processes on the real UAV
//     environment, N = 1, 2, 4, 8, 16, 32: total env steps/s, transitions/s received, lost, learner
//     updates/s, RSS and threads per worker, idle CPU.
// --json prints one line:
// {"suite":"transport","scaling":[...],"transport_only_transitions_per_s":..}
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "transport/dummy_env.h"
#include "transport/learner_service.h"
#include "transport/process.h"
#include "transport/transport_dds.h"
#include "transport/worker_loop.h"

namespace {

using namespace wingman::transport;
using nlohmann::json;
namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct Args {
  bool json = false;
  double seconds = 8;  // measured window per configuration (after a warm-up)
  double warmup = 2;
  std::vector<int> workers = {1, 2, 4, 8, 16, 32};
  int transport_only_workers = 8;
  int envs_per_worker = 16;
  int batch_transitions = 0;  // transport-only: transitions per DDS sample (0: the default)
  std::vector<std::string> sets;  // scaling: --set KEY=VALUE for `wingman launch` (repeatable)
  bool scaling = true;
  bool transport_only = true;
};

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoi(item));
  return out;
}

Args ParseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("missing value after " + s);
      return argv[++i];
    };
    if (s == "--json")
      a.json = true;
    else if (s == "--seconds")
      a.seconds = std::stod(next());
    else if (s == "--warmup")
      a.warmup = std::stod(next());
    else if (s == "--workers")
      a.workers = ParseList(next());
    else if (s == "--set")
      a.sets.push_back(next());
    else if (s == "--transport-only-workers")
      a.transport_only_workers = std::stoi(next());
    else if (s == "--envs-per-worker")
      a.envs_per_worker = std::stoi(next());
    else if (s == "--batch-transitions")
      a.batch_transitions = std::stoi(next());
    else if (s == "--only-transport")
      a.scaling = false;
    else if (s == "--only-scaling")
      a.transport_only = false;
    else
      throw std::invalid_argument("unknown argument '" + s + "'");
  }
  return a;
}

// ---- transport-only -----------------------------------------------------------------------------

[[noreturn]] void DummyWorkerProcess(int id, const TransportOptions& t, const std::string& run_id,
                                     int envs) {
  ::signal(SIGTERM, OnSignal);
  int rc = 0;
  try {
    auto transport = MakeDdsWorkerTransport(t, run_id);
    DummyEnvOptions eo;
    eo.num_envs = envs;
    eo.seed = 1000 * id;
    DummyEnv env(eo);
    WorkerLoopOptions o;
    o.worker_id = id;
    o.incarnation = 1;
    o.run_id = run_id;
    o.act_randomly = true;
    o.batch_transitions = t.batch_transitions;
    o.seed = id;
    const WorkerLoopStats s = RunWorkerLoop(o, env, nullptr, *transport, g_stop);
    rc = s.publish_failures == 0 ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dummy worker %d: %s\n", id, e.what());
    rc = 1;
  }
  std::_Exit(rc);
}

struct Sample {
  double wall_s = 0;
  uint64_t env_steps = 0;  // transitions received by the learner
  uint64_t updates = 0;
  uint64_t worker_steps = 0;  // env steps the workers report in their heartbeats
};

json WorkerUsage(const std::vector<pid_t>& pids) {
  double rss = 0, pss = 0, priv = 0;
  int threads = 0, n = 0;
  for (pid_t p : pids) {
    ProcessUsage u;
    if (ReadProcessUsage(p, &u)) {
      rss += u.rss_mb;
      pss += u.pss_mb;
      priv += u.private_mb;
      threads += u.threads;
      ++n;
    }
  }
  // VmRSS counts the shared libraries (Fast DDS, OpenSSL, the binary: about 23 MB) in every
  // process; PSS shares them out among the processes; private is the anonymous memory alone.
  return {{"rss_mb_per_worker", n ? rss / n : 0.0},
          {"pss_mb_per_worker", n ? pss / n : 0.0},
          {"private_mb_per_worker", n ? priv / n : 0.0},
          {"threads_per_worker", n ? static_cast<double>(threads) / n : 0.0}};
}

// Rate between the first sample at or after `from` and the last one.
double Rate(const std::vector<Sample>& samples, double from, uint64_t Sample::*field) {
  const Sample* a = nullptr;
  for (const auto& s : samples) {
    if (s.wall_s >= from) {
      a = &s;
      break;
    }
  }
  if (!a || samples.back().wall_s <= a->wall_s) return 0;
  return (samples.back().*field - a->*field) / (samples.back().wall_s - a->wall_s);
}

json RunTransportOnly(const Args& args, int workers, uint32_t domain) {
  TransportOptions t;
  t.domain_id = domain;
  if (args.batch_transitions > 0) t.batch_transitions = static_cast<uint32_t>(args.batch_transitions);
  const std::string run_id =
      "bench-transport-" + std::to_string(workers) + "-" + std::to_string(::getpid());
  std::vector<pid_t> pids;
  for (int w = 0; w < workers; ++w) {
    const pid_t pid = ::fork();
    if (pid == 0) DummyWorkerProcess(w, t, run_id, args.envs_per_worker);
    pids.push_back(pid);
  }
  json usage;
  std::vector<Sample> samples;
  double idle_fraction = 0;
  json inbox;
  {
    auto learner = MakeDdsLearnerTransport(t, run_id, TransitionSpec{14, 5, 4096});
    LearnerServiceOptions lo;
    lo.run_id = run_id;
    lo.train = false;
    lo.metrics_period_s = 0.25;
    std::atomic<bool> service_stop{false};
    std::unique_ptr<IdleCpuMeter> meter;
    std::atomic<bool> window_over{false};
    // The learner keeps draining while the workers stop, so that they can finish cleanly.
    std::thread stopper([&] {
      while (!window_over && !g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      for (pid_t p : pids) ::kill(p, SIGTERM);
      for (pid_t p : pids) ::waitpid(p, nullptr, 0);
      service_stop = true;
    });
    RunLearnerService(
        lo, nullptr, *learner, nullptr,
        [&](const json& rec) {
          if (rec["type"] != "learner" || window_over) return;
          const double now = rec["wall_s"];
          samples.push_back({now, rec["env_steps"], rec["updates"]});
          if (!meter && now >= args.warmup) meter = std::make_unique<IdleCpuMeter>();
          if (usage.is_null() && now >= args.warmup + args.seconds / 2) usage = WorkerUsage(pids);
          if (now >= args.warmup + args.seconds) {
            idle_fraction = meter ? meter->IdleFractionSinceStart() : 0;
            window_over = true;
          }
        },
        service_stop);
    stopper.join();
    inbox = InboxJson(learner->inbox());
  }
  const double rate = Rate(samples, args.warmup, &Sample::env_steps);
  json out = {{"workers", workers},
              {"batch_transitions", t.batch_transitions},
              {"transitions_per_s", rate},
              {"env_steps_per_s", rate},
              {"lost", inbox["lost_batches"]},
              {"rejected", inbox["rejected_total"]},
              {"received", inbox["transitions"]},
              {"idle_cpu", idle_fraction}};
  out.update(usage.is_null() ? WorkerUsage({}) : usage);
  return out;
}

// ---- scaling: `wingman launch` with N workers on the real environment, DDQN training ----------

std::string WingmanBinary() {
  const fs::path self = SelfExecutable();
  return (self.parent_path().parent_path() / "wingman").string();  // build/bench/.. = build/
}

// A small fixture scenario set (the speed of an env step does not depend on how many scenarios
// there are; generating the default 1300 in each of 32 workers would dominate the benchmark).
std::string ScalingConfig(const fs::path& dir, int workers, int envs, double seconds,
                          uint32_t domain) {
  const fs::path file = dir / "bench.yaml";
  std::ofstream out(file);
  out << "seed: 1\n"
      << "run: {dir: '" << dir.string() << "', name: n" << workers << "}\n"
      << "scenarios: {train_per_place: 10, held_out: 30, held_out_map_per_place: 1, "
         "held_out_maps: ['city:seed=1001'], starts_per_setup: 5}\n"
      << "train: {algo: ddqn, budget: 1000000000000, replay_ratio: 0.25, learning_starts: 2000}\n"
      << "replay: {capacity: 200000, n_step: 1}\n"
      << "eval: {set: held_out, episodes: 30}\n"
      << "launch: {workers: " << workers << ", envs_per_worker: " << envs
      << ", max_seconds: " << seconds << ", eval_period_s: 1000000, target_success: 0"
      // A machine given to training: the workers below the learner and off its CPU
      // (--set launch.worker_nice=0 --set launch.learner_cpus=0 for the defaults).
      << ", worker_nice: 19, learner_cpus: 1";
  out << "}\n"
      << "transport: {domain_id: " << domain << "}\n";
  return file.string();
}

std::vector<std::string> LaunchArgs(const std::string& config, const std::vector<std::string>& sets) {
  std::vector<std::string> argv = {WingmanBinary(), "launch", "--config", config};
  for (const std::string& kv : sets) {
    argv.push_back("--set");
    argv.push_back(kv);
  }
  return argv;
}

json RunScalingPoint(const Args& args, int workers, uint32_t domain) {
  const fs::path dir =
      fs::temp_directory_path() / ("wingman-bench-transport-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // Start-up (scenario preparation, discovery) grows with N on 2 cores: the window starts when all
  // N workers are alive and the learner has updated, then lasts args.seconds.
  const double budget = 120 + args.warmup + args.seconds;
  const std::string config = ScalingConfig(dir, workers, args.envs_per_worker, budget, domain);
  const pid_t launch =
      SpawnProcess(LaunchArgs(config, args.sets),
                   (dir / ("launch-" + std::to_string(workers) + ".log")).string());
  const fs::path metrics = dir / ("n" + std::to_string(workers)) / "metrics.jsonl";
  std::vector<Sample> samples;
  json usage, last;
  double window_start = -1;
  std::unique_ptr<IdleCpuMeter> meter;
  double idle_fraction = 0;
  size_t lines_seen = 0;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    int status = 0;
    if (::waitpid(launch, &status, WNOHANG) == launch) break;
    std::ifstream in(metrics);
    std::string line;
    size_t n = 0;
    while (std::getline(in, line)) {
      if (++n <= lines_seen || line.empty()) continue;
      try {
        json j = json::parse(line);
        if (j.value("type", "") == "learner") last = std::move(j);
      } catch (const json::exception&) {
        --n;  // a line being written: read it again next time
        break;
      }
    }
    lines_seen = n;
    if (last.is_null()) continue;
    const double now = last["wall_s"];
    if (window_start < 0) {
      if (last["inbox"]["workers_alive"].get<int>() < workers ||
          last["updates"].get<uint64_t>() == 0)
        continue;
      window_start = now + args.warmup;
    }
    if (now < window_start) continue;
    if (!meter) meter = std::make_unique<IdleCpuMeter>();
    if (samples.empty() || samples.back().wall_s < now) {
      uint64_t worker_steps = 0;
      for (const auto& w : last["inbox"]["workers"]) worker_steps += w["env_steps"].get<uint64_t>();
      samples.push_back({now, last["env_steps"], last["updates"], worker_steps});
    }
    if (usage.is_null() && now >= window_start + args.seconds / 2) {
      std::vector<pid_t> pids;
      for (const auto& w : last["inbox"]["workers"]) pids.push_back(w["pid"].get<pid_t>());
      usage = WorkerUsage(pids);
    }
    if (now >= window_start + args.seconds) {
      idle_fraction = meter->IdleFractionSinceStart();
      break;
    }
  }
  ::kill(launch, SIGINT);
  ::waitpid(launch, nullptr, 0);
  json out = {{"workers", workers},
              {"env_steps_per_s", samples.size() > 1 ? Rate(samples, 0, &Sample::worker_steps) : 0},
              {"transitions_per_s", samples.size() > 1 ? Rate(samples, 0, &Sample::env_steps) : 0},
              {"updates_per_s", samples.size() > 1 ? Rate(samples, 0, &Sample::updates) : 0},
              {"idle_cpu", idle_fraction}};
  // Lost and rejected over the whole run, from the learner's final record.
  try {
    std::ifstream in(dir / ("n" + std::to_string(workers)) / "learner.json");
    const json l = json::parse(in);
    out["lost"] = l["transport"]["lost_batches"];
    out["rejected"] = l["transport"]["rejected_total"];
    out["received"] = l["transport"]["transitions"];
  } catch (const std::exception&) {
    out["lost"] = last.is_null() ? json() : last["inbox"]["lost_batches"];
  }
  out.update(usage.is_null() ? WorkerUsage({}) : usage);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  Args args;
  try {
    args = ParseArgs(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "wingman_bench_transport: " << e.what() << "\n";
    return 2;
  }
  ::signal(SIGINT, OnSignal);
  ::signal(SIGPIPE, SIG_IGN);
  const uint32_t domain = 60 + ::getpid() % 100;
  json result = {{"suite", "transport"}};
  if (args.transport_only) {
    const json t = RunTransportOnly(args, args.transport_only_workers, domain);
    result["transport_only"] = t;
    result["transport_only_transitions_per_s"] = t["transitions_per_s"];
    if (!args.json) {
      std::printf(
          "transport only, %d workers x %d envs: %.0f transitions/s received, %s lost, "
          "RSS %.1f MB (PSS %.1f) and %.0f threads per worker, idle CPU %.0f%%\n",
          args.transport_only_workers, args.envs_per_worker, t["transitions_per_s"].get<double>(),
          t["lost"].dump().c_str(), t["rss_mb_per_worker"].get<double>(),
          t["pss_mb_per_worker"].get<double>(),
          t["threads_per_worker"].get<double>(), 100 * t["idle_cpu"].get<double>());
    }
  }
  if (args.scaling) {
    json rows = json::array();
    for (int n : args.workers) {
      const json row = RunScalingPoint(args, n, domain + 1);
      rows.push_back(row);
      if (!args.json) {
        std::printf(
            "scaling, %2d workers x %d envs: %8.0f env steps/s, %8.0f transitions/s, "
            "lost %s, %6.0f updates/s, RSS %.1f MB (PSS %.1f, private %.1f) and %.0f threads "
            "per worker, idle CPU %.0f%%\n",
            n, args.envs_per_worker, row["env_steps_per_s"].get<double>(),
            row["transitions_per_s"].get<double>(), row["lost"].dump().c_str(),
            row["updates_per_s"].get<double>(), row["rss_mb_per_worker"].get<double>(),
            row["pss_mb_per_worker"].get<double>(), row["private_mb_per_worker"].get<double>(),
            row["threads_per_worker"].get<double>(), 100 * row["idle_cpu"].get<double>());
        std::fflush(stdout);
      }
      if (g_stop) break;
    }
    result["scaling"] = rows;
  }
  CleanDdsSharedMemory();
  if (args.json) std::cout << result.dump() << std::endl;
  return 0;
}
