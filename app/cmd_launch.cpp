// `wingman launch [--algo ddqn] [--workers N] [--envs-per-worker E]`
// The everyday command: starts the learner and N worker processes (fork/exec of this executable,
// each its own DDS participant, output in the run folder's logs/), shows one progress line for the
// whole run, restarts a worker that dies, stops everything on Ctrl-C or when the learner reaches
// its budget or target success rate, cleans the shared-memory segments killed processes leave,
// and writes summary.json. With no arguments: DDQN with launch.workers workers.
// A learner that is killed or crashes is restarted with --resume (launch.restart_learner);
// `--resume RUN_DIR` continues a stopped run (same run id, counters, metrics.jsonl); `--secure`
// runs every process with its role's DDS-Security identity (app/launch_security.h).
// It also starts the live dashboard (`wingman dashboard`, a passive DDS subscriber; port
// dashboard.port, a free one if taken) and prints its URL; --no-dashboard or dashboard.launch =
// false turns it off. The dashboard is stopped last, after the learner and the workers.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <thread>

#include "app/command.h"
#include "app/launch_security.h"
#include "app/learner_env.h"
#include "common/run_dir.h"
#include "transport/process.h"
#include "transport/weights_auth.h"

namespace wingman::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct LaunchArgs {
  ConfigArgs config;
  std::string algo;
  uint32_t workers = 0;
  uint32_t envs_per_worker = 0;
  std::string resume;       // run folder to continue (its config.yaml, run id, checkpoints)
  bool secure = false;      // DDS-Security (app/launch_security.h)
  std::string credentials;  // with --secure: credentials folder (default: made in RUN/credentials)
  bool no_dashboard = false;
};

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The last complete line of metrics.jsonl with "type": "learner" (and the last evaluation).
struct Progress {
  nlohmann::json learner, eval;
};
void ReadProgress(const fs::path& file, Progress* p) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      nlohmann::json j = nlohmann::json::parse(line);
      if (j.value("type", "") == "learner")
        p->learner = std::move(j);
      else if (j.value("type", "") == "eval")
        p->eval = std::move(j);
    } catch (const nlohmann::json::exception&) {  // a line being written
    }
  }
}

void PrintProgress(const Progress& p, double wall_s, uint32_t workers, uint64_t restarts) {
  if (p.learner.is_null()) {
    std::fprintf(stderr, "\r[%5.0f s] starting learner and %u workers...", wall_s, workers);
    return;
  }
  const auto& l = p.learner;
  const double eval = p.eval.is_null() ? -1 : p.eval["eval"].value("success_rate", 0.0);
  std::fprintf(stderr,
               "\r[%5.0f s] env steps %9lu (%7.0f/s)  updates %8lu (%5.0f/s)  episodes %7lu  "
               "train success %.2f  eval %s  workers alive %lu/%u  restarts %lu  lost %lu   ",
               wall_s, l["env_steps"].get<unsigned long>(), l["env_steps_per_s"].get<double>(),
               l["updates"].get<unsigned long>(), l["updates_per_s"].get<double>(),
               l["episodes"].get<unsigned long>(), l["train_success_rate"].get<double>(),
               eval < 0 ? "  -  " : fmt::format("{:.3f}", eval).c_str(),
               l["inbox"]["workers_alive"].get<unsigned long>(), workers,
               static_cast<unsigned long>(restarts),
               l["inbox"]["lost_batches"].get<unsigned long>());
}

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string NewRunId(const std::string& name) {
  std::random_device rd;
  return fmt::format("{}-{:08x}", name, rd());
}

// Every process the launcher starts, and every restart, gets a DDS participant id that no earlier
// process of this launch had. A restart that took a SIGKILLed process's id would listen on its
// shared-memory port names; Fast DDS 2.9.1 then recreates that "zombie" port while the live peers
// keep writing into the old, unlinked segment, and the restarted process never hears from them (a
// restarted learner got no transitions and no heartbeats, ever). Other runs may share the domain
// (their samples are ignored and counted), so the ids start at an offset drawn from the run id and
// skip any id whose ports another participant holds: a shared-memory port segment in /dev/shm or
// a bound UDP unicast port. Ids wrap only past the last one whose ports fit below 65535.
class ParticipantIds {
 public:
  ParticipantIds(uint32_t domain, const std::string& run_id)
      : domain_(domain), count_((65535 - 7411 - 250 * domain) / 2 + 1) {
    next_ = static_cast<uint32_t>(std::hash<std::string>{}(run_id) % count_);
  }
  std::vector<std::string> Next() {
    uint32_t id = next_++ % count_;
    for (uint32_t tries = 1; tries < count_ && InUse(id); ++tries) id = next_++ % count_;
    return {"--set", "transport.participant_id=" + std::to_string(id)};
  }

 private:
  bool InUse(uint32_t id) const {
    const uint32_t meta = 7400 + 250 * domain_ + 10 + 2 * id;  // metatraffic, then user unicast
    for (uint32_t port : {meta, meta + 1}) {
      std::error_code ec;
      if (fs::exists("/dev/shm/fastrtps_port" + std::to_string(port), ec)) return true;
      const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
      if (fd < 0) continue;
      sockaddr_in addr{};
      addr.sin_family = AF_INET;
      addr.sin_addr.s_addr = htonl(INADDR_ANY);
      addr.sin_port = htons(static_cast<uint16_t>(port));
      const bool bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
      ::close(fd);
      if (!bound) return true;
    }
    return false;
  }
  const uint32_t domain_;
  const uint32_t count_;
  uint32_t next_ = 0;
};

// The dashboard's side of a launch: a process of its own that writes its URL into the run folder.
struct DashboardProcess {
  pid_t pid = -1;
  fs::path url_file;
  std::string url;  // once known
};

DashboardProcess SpawnDashboard(const std::string& self, const std::string& config_file,
                                const RunDir& dir, const std::string& run_id, ParticipantIds& ids,
                                const std::vector<int>& cpus) {
  DashboardProcess d;
  d.url_file = dir.root() / "dashboard.url";
  std::error_code ec;
  fs::remove(d.url_file, ec);
  d.pid = transport::SpawnProcess(Concat({self, "dashboard", "--config", config_file, "--run-dir",
                                          dir.root().string(), "--run-id", run_id, "--record",
                                          dir.root().string(), "--url-file", d.url_file.string()},
                                         ids.Next()),
                                  (dir.logs_dir() / "dashboard.log").string(),
                                  transport::SpawnOptions{.parent_death_signal = SIGTERM,
                                                          .cpus = cpus});
  return d;
}

// Once the dashboard wrote its URL: prints it, and opens it when asked to and a display exists.
void AnnounceDashboard(DashboardProcess* d, bool open_browser) {
  if (d->pid <= 0 || !d->url.empty() || !fs::exists(d->url_file)) return;
  std::ifstream in(d->url_file);
  std::string url;
  if (!std::getline(in, url) || url.empty()) return;  // being written
  d->url = url;
  std::fprintf(stderr, "\n");
  spdlog::info("dashboard: {} (logs/dashboard.log)", url);
  const bool display = std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY");
  if (open_browser && display && ::access("/usr/bin/xdg-open", X_OK) == 0) {
    transport::SpawnProcess({"/usr/bin/xdg-open", url}, "/dev/null");  // reaped by the main loop
  }
}

// SIGTERM, up to `grace_s` for it to exit, then SIGKILL. Waits for this pid only.
void StopOne(pid_t pid, const char* role, double grace_s) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  const auto t0 = Clock::now();
  while (Since(t0) < grace_s) {
    const pid_t r = ::waitpid(pid, nullptr, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD)) return;  // exited (or already reaped)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  spdlog::warn("{} (pid {}) did not stop within {:.0f} s: killed", role, pid, grace_s);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

// Sends SIGTERM, waits up to `grace_s`, then SIGKILL.
void StopProcesses(std::map<pid_t, std::string>& live, double grace_s) {
  for (auto& [pid, role] : live) ::kill(pid, SIGTERM);
  const auto t0 = Clock::now();
  while (!live.empty() && Since(t0) < grace_s) {
    // Each of these pids (not waitpid(-1): that could reap another child and miss these).
    for (auto it = live.begin(); it != live.end();) {
      const pid_t r = ::waitpid(it->first, nullptr, WNOHANG);
      if (r == it->first || (r < 0 && errno == ECHILD)) {
        it = live.erase(it);
      } else {
        ++it;
      }
    }
    if (!live.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& [pid, role] : live) {
    spdlog::warn("{} (pid {}) did not stop within {:.0f} s: killed", role, pid, grace_s);
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  live.clear();
}

int RunLaunch(const LaunchArgs& args) {
  std::vector<std::string> extra;
  if (!args.algo.empty()) extra.push_back("train.algo=" + args.algo);
  if (args.workers > 0) extra.push_back("launch.workers=" + std::to_string(args.workers));
  if (args.envs_per_worker > 0) {
    extra.push_back("launch.envs_per_worker=" + std::to_string(args.envs_per_worker));
  }
  if (args.no_dashboard) extra.push_back("dashboard.launch=false");
  ConfigArgs config_args = args.config;
  if (!args.resume.empty()) {
    if (config_args.file.empty()) config_args.file = (fs::path(args.resume) / "config.yaml").string();
    if (!fs::exists(config_args.file)) {
      throw ConfigError("--resume " + args.resume + ": no config.yaml (not a run folder)");
    }
  }
  AppConfig config = ResolveAppConfig(config_args, extra);
  if (MaybePrintConfig(args.config, config)) return kExitOk;
  if (config.transport.kind != "dds") {
    throw ConfigError("transport.kind = '" + config.transport.kind +
                      "': `wingman launch` runs separate processes over DDS; in one process use "
                      "`wingman train --transport inproc`");
  }
  const std::string name = !args.resume.empty()    ? fs::path(args.resume).filename().string()
                           : config.run.name.empty() ? RunDir::NewRunName("launch")
                                                     : config.run.name;
  RunDir dir(args.resume.empty() ? fs::path(config.run.dir) / name : fs::path(args.resume));
  SetupLogging(dir.logs_dir() / "launch.log", config.run.log_level);
  // Every process reads this one resolved config: the same seeds, sizes and options everywhere.
  WriteFileAtomic(dir.config_file(), PrintConfig(config));
  // The run id outlives restarts: a resumed run keeps it (workers, dashboard: one run).
  std::string run_id;
  if (!args.resume.empty()) std::getline(std::ifstream(dir.root() / "run_id"), run_id);
  if (run_id.empty()) run_id = NewRunId(name);
  WriteFileAtomic(dir.root() / "run_id", run_id + "\n");
  std::map<std::string, std::string> secure;  // role -> Fast DDS profile file with its identity
  if (args.secure) {  // (the dashboard is not given an identity yet: it sees nothing then)
    secure = PrepareSecureProfiles(dir, args.credentials, config.transport.qos_file);
  }
  auto role_args = [&](const std::string& role) -> std::vector<std::string> {
    if (secure.empty()) return {};
    return {"--set", "transport.qos_file=" + secure[role]};
  };
  const std::string self = transport::SelfExecutable();
  const std::string config_file = fs::absolute(dir.config_file()).string();
  const uint32_t N = config.launch.workers;
  spdlog::info("run {} (id {}): {} with {} workers x {} envs on DDS domain {}; logs in {}",
               dir.root().string(), run_id, config.train.algo, N, config.launch.envs_per_worker,
               config.transport.domain_id, dir.logs_dir().string());

  ::signal(SIGINT, OnSignal);
  ::signal(SIGTERM, OnSignal);
  ::signal(SIGPIPE, SIG_IGN);
  const auto t0 = Clock::now();
  ParticipantIds participant_ids(config.transport.domain_id, run_id);
  // The dashboard first, so that its page shows the run from the start.
  DashboardProcess dashboard;
  // The workers and the dashboard off the last launch.learner_cpus CPUs of the launcher's set:
  // the learner's training thread has them to itself (cmd_learner.cpp).
  const transport::CpuSplit split = transport::SplitLastCpus(config.launch.learner_cpus);
  if (!split.empty()) {
    spdlog::info("workers and dashboard on CPUs {}; CPUs {} kept for the learner's training "
                 "thread (launch.learner_cpus)",
                 fmt::join(split.rest, ","), fmt::join(split.last, ","));
  }
  if (config.dashboard.launch) {
    dashboard = SpawnDashboard(self, config_file, dir, run_id, participant_ids, split.rest);
  }
  std::map<pid_t, std::string> live;  // pid -> role
  std::map<uint32_t, pid_t> worker_pid;
  std::map<uint32_t, double> restart_at;  // worker id -> time to restart it
  uint64_t restarts = 0;
  // Workers below the learner (launch.worker_nice). Like the learner and the dashboard, they get
  // SIGTERM should the launcher die (even by SIGKILL): nothing of a run outlives its launcher.
  // The run key (transport/weights_auth.h): the learner signs its weights with it and the workers
  // load only weights that verify. Drawn per launch, handed to the children in their environment
  // only (never on a command line or in the run folder).
  const std::string run_key =
      std::string(transport::kRunKeyVariable) + "=" + transport::RunKeyHex(transport::NewRunKey());
  transport::SpawnOptions worker_spawn;
  worker_spawn.parent_death_signal = SIGTERM;
  worker_spawn.env = {run_key};
  if (config.launch.worker_nice > 0) {
    worker_spawn.own_session = true;
    worker_spawn.nice = config.launch.worker_nice;
  }
  worker_spawn.cpus = split.rest;
  auto spawn_worker = [&](uint32_t id) {
    const pid_t pid =
        transport::SpawnProcess(Concat(Concat({self, "worker", "--id", std::to_string(id),
                                               "--run-id", run_id, "--config", config_file},
                                              role_args("worker")),
                                       participant_ids.Next()),
                                (dir.logs_dir() / fmt::format("worker-{}.log", id)).string(),
                                worker_spawn);
    live[pid] = fmt::format("worker {}", id);
    worker_pid[id] = pid;
  };
  // A resumed learner (--resume) continues from the run's newest training-state checkpoint.
  auto spawn_learner = [&](bool resume) {
    return transport::SpawnProcess(
        Concat(Concat({self, "learner", resume ? "--resume" : "--run-dir", dir.root().string(),
                       "--run-id", run_id, "--config", config_file, "--linger-s", "120"},
                      role_args("learner")),
               participant_ids.Next()),
        (dir.logs_dir() / "learner.log").string(),
        transport::SpawnOptions{.own_session = config.launch.learner_own_session,
                                .parent_death_signal = SIGTERM,
                                .env = {run_key},
                                .nice = 0,
                                .cpus = {}});
  };
  pid_t learner = spawn_learner(!args.resume.empty());
  uint64_t learner_restarts = 0;
  live[learner] = "learner";
  for (uint32_t i = 0; i < N; ++i) spawn_worker(i);

  int learner_status = -1;
  Progress progress;
  auto last_display = Clock::now();
  // The learner is done when it has written learner.json (it then waits, --linger-s, for the
  // workers to stop first: see LingerUntilStopped). A file from an earlier incarnation of the run
  // (--resume) is older than this launch.
  const fs::path result_file = dir.root() / "learner.json";
  const auto launched = fs::file_time_type::clock::now();
  auto learner_done = [&] {
    std::error_code ec;
    const auto t = fs::last_write_time(result_file, ec);
    return !ec && t >= launched;
  };
  while (!g_stop) {
    if (learner_done()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid == learner) {
      live.erase(pid);
      // Killed (SIGKILL, OOM, a crash): a new learner resumes the run. An exit status is the
      // learner's own verdict (done, bad input, an error that would repeat): not restarted.
      const bool crashed = WIFSIGNALED(status);
      if (crashed && config.launch.restart_learner && learner_restarts < config.launch.max_restarts) {
        spdlog::warn("learner (pid {}) died ({} {}): resuming it from its last checkpoint", pid,
                     WIFSIGNALED(status) ? "signal" : "exit status",
                     WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
        transport::CleanDdsSharedMemory();
        learner = spawn_learner(true);
        live[learner] = "learner";
        ++learner_restarts;
        continue;
      }
      learner_status = status;
      break;
    }
    if (pid > 0 && pid == dashboard.pid) {  // training goes on without it
      spdlog::warn("the dashboard (pid {}) exited ({} {}); see logs/dashboard.log", pid,
                   WIFSIGNALED(status) ? "signal" : "exit status",
                   WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
      dashboard.pid = -1;
      continue;
    }
    if (pid > 0 && !live.count(pid)) continue;  // xdg-open
    if (pid > 0) {
      const std::string role = live[pid];
      live.erase(pid);
      for (auto& [id, p] : worker_pid) {
        if (p != pid) continue;
        p = -1;
        spdlog::warn("{} (pid {}) died ({} {}); logs/worker-{}.log", role, pid,
                     WIFSIGNALED(status) ? "signal" : "exit status",
                     WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status), id);
        if (config.launch.restart_workers && restarts < config.launch.max_restarts) {
          restart_at[id] = Since(t0) + config.launch.restart_delay_s;
        }
      }
      continue;
    }
    for (auto it = restart_at.begin(); it != restart_at.end();) {
      if (Since(t0) < it->second) {
        ++it;
        continue;
      }
      const int cleaned = transport::CleanDdsSharedMemory();  // the dead process's segments
      spawn_worker(it->first);
      ++restarts;
      spdlog::info("worker {} restarted (pid {}, {} shared-memory leftovers cleaned)", it->first,
                   worker_pid[it->first], cleaned);
      it = restart_at.erase(it);
    }
    AnnounceDashboard(&dashboard, config.dashboard.open_browser);
    if (Since(last_display) >= 1.0) {
      ReadProgress(dir.metrics_file(), &progress);
      PrintProgress(progress, Since(t0), N, restarts);
      last_display = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::fprintf(stderr, "\n");
  if (g_stop) spdlog::info("stopping (signal): the learner finishes with a final evaluation");
  // The workers first, while the learner's readers are still there (Fast DDS 2.9.1 can deadlock a
  // writer whose reader leaves mid-write), then the learner: done, it is waiting for SIGTERM;
  // stopped by a signal, it makes its final checkpoint and evaluation now.
  if (learner_status < 0) live.erase(learner);
  StopProcesses(live, 10);
  if (learner_status < 0) {
    std::map<pid_t, std::string> l = {{learner, "learner"}};
    StopProcesses(l, 600);  // the final held-out evaluation may take a while
  }
  StopOne(dashboard.pid, "the dashboard", 10);
  const int cleaned = transport::CleanDdsSharedMemory();

  nlohmann::json learner_json;
  try {
    std::ifstream in(dir.root() / "learner.json");
    learner_json = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    spdlog::error("the learner wrote no result ({}); see {}", e.what(),
                  (dir.logs_dir() / "learner.log").string());
    return kExitFailure;
  }
  const nlohmann::json summary = {
      {"algo", config.train.algo},
      {"workers", N},
      {"envs_per_worker", config.launch.envs_per_worker},
      {"env_steps", learner_json["env_steps"]},
      {"updates", learner_json["updates"]},
      {"episodes", learner_json["episodes"]},
      {"wall_s", Since(t0)},
      {"learner_wall_s", learner_json["wall_s"]},
      {"stop_reason", g_stop ? "signal" : learner_json["stop_reason"].get<std::string>()},
      {"time_to_success_s", learner_json["time_to_success_s"]},
      {"final_eval", learner_json["final_eval"]},
      {"worker_restarts", restarts},
      {"learner_restarts", learner_restarts},
      {"secure", args.secure},
      {"lost_batches", learner_json["transport"]["lost_batches"]},
      {"rejected", learner_json["transport"]["rejected"]},
      {"foreign_run", learner_json["transport"]["foreign_run"]},
      {"impersonation", learner_json["transport"]["impersonation"]},
      {"shm_cleaned", cleaned},
      {"run_id", run_id}};
  WriteFileAtomic(dir.summary_file(), summary.dump(2) + "\n");
  if (!g_stop) WriteTestTiers(config, dir, report::TierCheckpoint(dir.root()));
  spdlog::info(
      "done ({}) in {:.0f} s: {} env steps, {} updates, validation success {}; {}",
      summary["stop_reason"].get<std::string>(), Since(t0), summary["env_steps"].dump(),
      summary["updates"].dump(),
      summary["final_eval"].is_object() ? summary["final_eval"]["success_rate"].dump() : "-",
      dir.summary_file().string());
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<LaunchArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algo", args->algo, "dqn | ddqn | dueling | a2c | a3c | ppo (sets train.algo)")
      ->check(CLI::IsMember({"dqn", "ddqn", "dueling", "a2c", "a3c", "ppo"}));
  cmd.add_option("--workers", args->workers, "worker processes (sets launch.workers)")
      ->check(CLI::Range(1, 256));
  cmd.add_option("--envs-per-worker", args->envs_per_worker,
                 "environments per worker (sets launch.envs_per_worker)")
      ->check(CLI::Range(1, 4096));
  cmd.add_option("--resume", args->resume,
                 "continue the run in this folder: its config.yaml and run id, the learner from "
                 "its newest training-state checkpoint, metrics.jsonl appended")
      ->check(CLI::ExistingDirectory);
  cmd.add_flag("--secure", args->secure,
               "DDS-Security: one identity per role (deploy/security), file:// URIs in a profile "
               "file per role under RUN/security");
  cmd.add_option("--credentials", args->credentials,
                 "with --secure: a make-credentials folder (default: made once in RUN/credentials)")
      ->check(CLI::ExistingDirectory);
  cmd.add_flag("--no-dashboard", args->no_dashboard,
               "do not start the live dashboard (sets dashboard.launch = false)");
  return [args] { return RunLaunch(*args); };
}

}  // namespace

WINGMAN_COMMAND(launch, "launch",
                "distributed training: the learner and N worker processes over DDS, one run folder",
                60, Setup);

}  // namespace wingman::app
