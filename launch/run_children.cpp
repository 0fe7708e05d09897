#include "launch/run_children.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>

#include "common/run_dir.h"
#include "launch/participant_ids.h"
#include "launch/secure_profiles.h"
#include "transport/process.h"
#include "transport/weights_auth.h"

namespace wingman::launch {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// What every start of one role shares; the participant ids are drawn per start.
struct Roles {
  RunChildrenOptions options;
  ParticipantIds ids;

  std::vector<std::string> Profile(const std::string& role) const {
    const auto it = options.role_profiles.find(role);
    if (it == options.role_profiles.end()) return {};
    return {"--set", "transport.qos_file=" + it->second};
  }
  std::string Log(const std::string& name) const {
    return (options.run_dir / "logs" / name).string();
  }

  ChildSpec Dashboard() {
    const std::string root = options.run_dir.string();
    const fs::path url_file = options.run_dir / "dashboard.url";
    std::error_code ec;
    fs::remove(url_file, ec);  // ReadDashboardUrl: only this dashboard's
    transport::SpawnOptions spawn;
    spawn.parent_death_signal = SIGTERM;
    spawn.cpus = options.cpus;
    return {
        Concat({options.executable, "dashboard", "--config", options.config_file, "--run-dir", root,
                "--run-id", options.run_id, "--record", root, "--url-file", url_file.string()},
               ids.NextArgs()),
        Log("dashboard.log"), spawn};
  }

  // A resumed learner continues from the run's newest training-state checkpoint.
  ChildSpec Learner(bool resume) {
    return {Concat(Concat({options.executable, "learner", resume ? "--resume" : "--run-dir",
                           options.run_dir.string(), "--run-id", options.run_id, "--config",
                           options.config_file, "--linger-s", "120"},
                          Profile("learner")),
                   ids.NextArgs()),
            Log("learner.log"),
            transport::SpawnOptions{.own_session = options.launch.learner_own_session,
                                    .parent_death_signal = SIGTERM,
                                    .env = {options.run_key_entry},
                                    .nice = 0,
                                    .cpus = {}}};
  }

  // Below the learner with launch.worker_nice: in a session (and scheduling group) of its own.
  ChildSpec Worker(uint32_t id) {
    transport::SpawnOptions spawn;
    spawn.parent_death_signal = SIGTERM;
    spawn.env = {options.run_key_entry};
    if (options.launch.worker_nice > 0) {
      spawn.own_session = true;
      spawn.nice = options.launch.worker_nice;
    }
    spawn.cpus = options.cpus;
    return {Concat(Concat({options.executable, "worker", "--id", std::to_string(id), "--run-id",
                           options.run_id, "--config", options.config_file},
                          Profile("worker")),
                   ids.NextArgs()),
            Log(fmt::format("worker-{}.log", id)), spawn};
  }
};

}  // namespace

ChildFactory MakeRunChildren(const RunChildrenOptions& options) {
  auto roles =
      std::make_shared<Roles>(Roles{options, ParticipantIds(options.domain_id, options.run_id)});
  ChildFactory children;
  children.learner = [roles](bool resume) { return roles->Learner(resume); };
  children.worker = [roles](uint32_t id) { return roles->Worker(id); };
  if (options.dashboard) children.dashboard = [roles] { return roles->Dashboard(); };
  return children;
}

std::string NewRunKeyEntry() {
  return std::string(transport::kRunKeyVariable) + "=" +
         transport::RunKeyHex(transport::NewRunKey());
}

std::string NewRunId(const std::string& name) {
  std::random_device rd;
  return fmt::format("{}-{:08x}", name, rd());
}

std::string ResolveRunId(const fs::path& run_dir, bool resume) {
  std::string run_id;
  if (resume) std::getline(std::ifstream(run_dir / "run_id"), run_id);
  if (run_id.empty()) run_id = NewRunId(run_dir.filename().string());
  WriteFileAtomic(run_dir / "run_id", run_id + "\n");
  return run_id;
}

std::vector<int> WorkerCpus(uint32_t learner_cpus) {
  const transport::CpuSplit split = transport::SplitLastCpus(learner_cpus);
  if (!split.empty()) {
    spdlog::info(
        "workers and dashboard on CPUs {}; CPUs {} kept for the learner's training "
        "thread (launch.learner_cpus)",
        fmt::join(split.rest, ","), fmt::join(split.last, ","));
  }
  return split.rest;
}

RunChildrenOptions PrepareRunChildren(const RunDir& dir, const std::string& run_id,
                                      const RunChildrenRequest& request) {
  RunChildrenOptions o;
  o.executable = transport::SelfExecutable();
  o.run_dir = dir.root();
  o.config_file = fs::absolute(dir.config_file()).string();
  o.run_id = run_id;
  o.domain_id = request.domain_id;
  o.run_key_entry = NewRunKeyEntry();
  o.dashboard = request.dashboard;
  o.launch = request.launch;
  if (request.secure) {  // (the dashboard is not given an identity yet: it sees nothing then)
    o.role_profiles = PrepareSecureProfiles(dir, request.credentials, request.qos_file);
  }
  spdlog::info("run {} (id {}): {} with {} workers x {} envs on DDS domain {}; logs in {}",
               dir.root().string(), run_id, request.algo, request.launch.workers,
               request.launch.envs_per_worker, request.domain_id, dir.logs_dir().string());
  o.cpus = WorkerCpus(request.launch.learner_cpus);
  return o;
}

std::function<bool()> LearnerFinished(const fs::path& result_file) {
  const auto launched = fs::file_time_type::clock::now();
  return [result_file, launched] {
    std::error_code ec;
    const auto t = fs::last_write_time(result_file, ec);
    return !ec && t >= launched;
  };
}

std::string ReadDashboardUrl(const fs::path& url_file) {
  if (!fs::exists(url_file)) return "";
  std::ifstream in(url_file);
  std::string url;
  if (!std::getline(in, url)) return "";  // being written
  return url;
}

std::string AnnounceDashboard(const fs::path& url_file, bool open_browser) {
  const std::string url = ReadDashboardUrl(url_file);
  if (url.empty()) return url;
  std::fprintf(stderr, "\n");  // ends the progress line
  spdlog::info("dashboard: {} (logs/dashboard.log)", url);
  const bool display = std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY");
  if (open_browser && display && ::access("/usr/bin/xdg-open", X_OK) == 0) {
    transport::SpawnProcess({"/usr/bin/xdg-open", url}, "/dev/null");
  }
  return url;
}

SupervisorOptions SupervisorOptionsOf(const LaunchOptions& launch, bool resume) {
  SupervisorOptions o;
  o.workers = launch.workers;
  o.resume = resume;
  o.restart_workers = launch.restart_workers;
  o.max_restarts = launch.max_restarts;
  o.restart_delay_s = launch.restart_delay_s;
  o.restart_learner = launch.restart_learner;
  return o;
}

bool ReadLearnerResult(const fs::path& file, nlohmann::json* result, std::string* why) {
  try {
    std::ifstream in(file);
    *result = nlohmann::json::parse(in);
    return true;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

}  // namespace wingman::launch
