// The transport benchmark. Two parts:
//   transport-only: N worker processes (fork, each its own DDS participant) step the DummyEnv with
//     random actions and publish 64-transition batches; the learner process receives, validates and
//     counts them without training. Measures transitions/s received, lost batches, RSS and threads
//     per worker, idle CPU.
//   scaling: `wingman learner` (DDQN, training) and N `wingman worker` processes on the real UAV
//     environment, N = 1, 2, 4, 8, 16, 32: total env steps/s, transitions/s received, lost, learner
//     updates/s, RSS and threads per worker, idle CPU. The host's speed moves by a third from one
//     minute to the next, so every N is measured in --rounds R rounds (3), the order of N reversed
//     every other round, and each row gives the medians over the rounds (lost: the sum).
// --json prints one line:
// {"suite":"transport","scaling":[...],"transport_only_transitions_per_s":..}
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
  int rounds = 3;  // scaling: each N this many times, alternating the order of N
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
    else if (s == "--rounds") {
      a.rounds = std::stoi(next());
      if (a.rounds < 1) throw std::invalid_argument("--rounds must be at least 1");
    } else if (s == "--warmup")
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
  double worker_steps = 0;  // env steps the workers report in their heartbeats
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
template <class T>
double Rate(const std::vector<Sample>& samples, double from, T Sample::*field) {
  const Sample* a = nullptr;
  for (const auto& s : samples) {
    if (s.wall_s >= from) {
      a = &s;
      break;
    }
  }
  if (!a || samples.back().wall_s <= a->wall_s) return 0;
  return (static_cast<double>(samples.back().*field) - static_cast<double>(a->*field)) /
         (samples.back().wall_s - a->wall_s);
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
      << "scenarios: {mode: library, train_per_place: 10, held_out: 30, held_out_map_per_place: 1, "
         "held_out_maps: ['city:seed=1001'], starts_per_setup: 5}\n"
      << "train: {algo: ddqn, budget: 1000000000000, replay_ratio: 0.25, learning_starts: 2000}\n"
      << "replay: {capacity: 200000, n_step: 1}\n"
      << "eval: {tiers: [], set: held_out, episodes: 30}\n"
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
  std::string name = "n";  // the run folder (ScalingConfig's run.name)
  name += std::to_string(workers);
  const fs::path run = dir / name;
  const pid_t launch =
      SpawnProcess(LaunchArgs(config, args.sets), (dir / ("launch-" + name + ".log")).string());
  const fs::path metrics = run / "metrics.jsonl";
  std::vector<Sample> samples;
  json usage, last;
  std::vector<Sample> warmup;  // from all workers alive (ready_at) to the window
  double ready_at = -1, window_start = -1;
  bool steady = false;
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
    // The workers' env steps at the record's time: each heartbeat's count, moved on by the
    // worker's own rate for the heartbeat's age, at most one heartbeat period (0.25 s, the
    // default transport.heartbeat_s: unmoved, at N = 1 the count lags by up to a quarter of a
    // second's steps; a worker silent for longer is not assumed to have stepped).
    double worker_steps = 0;
    for (const auto& w : last["inbox"]["workers"]) {
      const double age = std::clamp(w.value("heartbeat_age_s", 0.0), 0.0, 0.25);
      worker_steps += w["env_steps"].get<double>() + w["env_steps_per_s"].get<double>() * age;
    }
    const Sample sample{now, last["env_steps"], last["updates"], worker_steps};
    if (window_start < 0) {
      if (ready_at < 0) {
        if (last["inbox"]["workers_alive"].get<int>() < workers ||
            last["updates"].get<uint64_t>() == 0)
          continue;
        ready_at = now;
      }
      if (warmup.empty() || warmup.back().wall_s < now) warmup.push_back(sample);
      if (now < ready_at + args.warmup) continue;
      // The window opens once the queues between the workers and the learner are full (the
      // workers held back by it): until then the workers step faster than the learner takes
      // in, by up to the queues' size (32 workers: 16 samples of 256 in each writer, 256 in
      // the reader, 16 in the inbox: about 4 s of the learner's intake). Full: the transitions
      // in flight (stepped, not yet received) grew by less than 3% of those received over the
      // last 4 s; at the latest after 30 s more.
      const Sample* before = nullptr;
      for (const Sample& w : warmup) {
        if (w.wall_s <= now - 4) before = &w;
      }
      const auto in_flight = [](const Sample& x) {
        return x.worker_steps - static_cast<double>(x.env_steps);
      };
      const bool full =
          before && in_flight(sample) - in_flight(*before) <
                        0.03 * static_cast<double>(sample.env_steps - before->env_steps);
      if (!full && now < ready_at + args.warmup + 30) continue;
      window_start = now;
      steady = full;
    }
    if (!meter) meter = std::make_unique<IdleCpuMeter>();
    if (samples.empty() || samples.back().wall_s < now) samples.push_back(sample);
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
              {"idle_cpu", idle_fraction},
              {"warmup_s", window_start >= 0 ? window_start - ready_at : 0.0},
              {"queues_full", steady}};
  // Lost and rejected over the whole run, from the learner's final record.
  try {
    std::ifstream in(run / "learner.json");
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

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

// One row per N from its rounds: the medians of the rates and sizes, the sums of the counts
// (lost, rejected, received), and the rounds' own rates.
json MergeRounds(int workers, const std::vector<json>& rounds) {
  json row = {{"workers", workers}, {"rounds", rounds.size()}};
  for (const char* key :
       {"env_steps_per_s", "transitions_per_s", "updates_per_s", "idle_cpu", "rss_mb_per_worker",
        "pss_mb_per_worker", "private_mb_per_worker", "threads_per_worker", "warmup_s"}) {
    std::vector<double> v;
    for (const json& r : rounds) v.push_back(r.value(key, 0.0));
    row[key] = Median(v);
  }
  for (const char* key : {"lost", "rejected", "received"}) {
    uint64_t sum = 0;
    bool known = true;  // null unless every round knew it
    for (const json& r : rounds) {
      if (r.contains(key) && r[key].is_number_unsigned())
        sum += r[key].get<uint64_t>();
      else
        known = false;
    }
    row[key] = known ? json(sum) : json();
  }
  bool full = true;
  for (const json& r : rounds) full = full && r.value("queues_full", false);
  row["queues_full"] = full;  // every round's window opened with the queues full
  json each = json::array();
  for (const json& r : rounds) {
    each.push_back({{"env_steps_per_s", r["env_steps_per_s"]},
                    {"transitions_per_s", r["transitions_per_s"]},
                    {"updates_per_s", r["updates_per_s"]}});
  }
  row["each_round"] = each;
  return row;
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
    std::vector<std::vector<json>> by_n(args.workers.size());
    for (int round = 0; round < args.rounds && !g_stop; ++round) {
      for (size_t k = 0; k < args.workers.size() && !g_stop; ++k) {
        const size_t i = round % 2 == 0 ? k : args.workers.size() - 1 - k;
        const int n = args.workers[i];
        const json row = RunScalingPoint(args, n, domain + 1);
        by_n[i].push_back(row);
        if (!args.json) {
          std::printf(
              "scaling, round %d, %2d workers x %d envs: %8.0f env steps/s, %8.0f transitions/s, "
              "lost %s, %6.0f updates/s, RSS %.1f MB (PSS %.1f, private %.1f) and %.0f threads "
              "per worker, idle CPU %.0f%% (window after %.0f s%s)\n",
              round + 1, n, args.envs_per_worker, row["env_steps_per_s"].get<double>(),
              row["transitions_per_s"].get<double>(), row["lost"].dump().c_str(),
              row["updates_per_s"].get<double>(), row["rss_mb_per_worker"].get<double>(),
              row["pss_mb_per_worker"].get<double>(), row["private_mb_per_worker"].get<double>(),
              row["threads_per_worker"].get<double>(), 100 * row["idle_cpu"].get<double>(),
              row["warmup_s"].get<double>(),
              row["queues_full"].get<bool>() ? "" : ", queues not full");
          std::fflush(stdout);
        }
      }
    }
    json rows = json::array();
    double best_steps = 0, best_transitions = 0;
    for (size_t i = 0; i < args.workers.size(); ++i) {
      if (by_n[i].empty()) continue;
      rows.push_back(MergeRounds(args.workers[i], by_n[i]));
      best_steps = std::max(best_steps, rows.back()["env_steps_per_s"].get<double>());
      best_transitions = std::max(best_transitions, rows.back()["transitions_per_s"].get<double>());
    }
    result["scaling"] = rows;
    if (!rows.empty() && best_steps > 0 && best_transitions > 0) {
      // The largest N against the best N, by the medians.
      const json& last = rows.back();
      result["largest_vs_best"] = {
          {"workers", last["workers"]},
          {"env_steps", last["env_steps_per_s"].get<double>() / best_steps},
          {"transitions", last["transitions_per_s"].get<double>() / best_transitions}};
    }
    if (!args.json) {
      std::printf("scaling, medians over %d round(s):\n", args.rounds);
      for (const json& row : rows) {
        std::printf(
            "  %2d workers: %8.0f env steps/s, %8.0f transitions/s, %6.0f updates/s, lost %s, "
            "RSS %.1f MB, %.0f threads per worker, idle CPU %.0f%%\n",
            row["workers"].get<int>(), row["env_steps_per_s"].get<double>(),
            row["transitions_per_s"].get<double>(), row["updates_per_s"].get<double>(),
            row["lost"].dump().c_str(), row["rss_mb_per_worker"].get<double>(),
            row["threads_per_worker"].get<double>(), 100 * row["idle_cpu"].get<double>());
      }
      if (result.contains("largest_vs_best")) {
        const json& r = result["largest_vs_best"];
        std::printf("  %d workers against the best: %.0f%% by env steps, %.0f%% by transitions\n",
                    r["workers"].get<int>(), 100 * r["env_steps"].get<double>(),
                    100 * r["transitions"].get<double>());
      }
    }
  }
  CleanDdsSharedMemory();
  if (args.json) std::cout << result.dump() << std::endl;
  return 0;
}
