#include "launch/supervisor.h"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <thread>

namespace wingman::launch {

double SteadyClock::NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void SteadyClock::SleepS(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

bool SupervisorOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(restart_delay_s >= 0)) return fail("restart_delay_s must be >= 0");
  if (!(poll_period_s > 0)) return fail("poll_period_s must be > 0");
  if (!(stop_poll_period_s > 0)) return fail("stop_poll_period_s must be > 0");
  if (!(worker_grace_s >= 0 && learner_grace_s >= 0 && dashboard_grace_s >= 0)) {
    return fail("the graces must be >= 0");
  }
  return true;
}

const char* ToString(Termination termination) {
  switch (termination) {
    case Termination::kLearnerDone:
      return "learner-done";
    case Termination::kStopRequested:
      return "stop-requested";
    case Termination::kLearnerExited:
      return "learner-exited";
    case Termination::kInvalidOptions:
      return "invalid-options";
  }
  return "unknown";
}

std::string WorkerRole(uint32_t id) { return "worker " + std::to_string(id); }

std::string DescribeStatus(int status) {
  return WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                             : "exit status " + std::to_string(WEXITSTATUS(status));
}

namespace {

// "logs/worker-0.log": a log file by its folder and name, as a run folder's reader finds it.
std::string ShortLogName(const std::string& log_file) {
  const std::filesystem::path path(log_file);
  return (path.parent_path().filename() / path.filename()).string();
}

}  // namespace

Supervisor::Supervisor(SupervisorOptions options, ChildFactory children, Clock* clock)
    : options_(std::move(options)),
      children_(std::move(children)),
      clock_(clock ? clock : &steady_),
      shm_() {}

double Supervisor::elapsed_s() const { return clock_->NowS() - t0_; }

pid_t Supervisor::Start(const std::string& role, const ChildSpec& spec) {
  const pid_t pid = transport::SpawnProcess(spec.argv, spec.log_file, spec.spawn);
  summary_.starts.push_back({role, pid, elapsed_s()});
  logs_[pid] = ShortLogName(spec.log_file);
  return pid;
}

void Supervisor::StartWorker(uint32_t id) {
  const pid_t pid = Start(WorkerRole(id), children_.worker(id));
  workers_[pid] = id;
  worker_started_[pid] = elapsed_s();
}

std::map<uint32_t, Supervisor::RunningWorker> Supervisor::running_workers() const {
  std::map<uint32_t, RunningWorker> out;
  for (const auto& [pid, id] : workers_) out[id] = {pid, worker_started_.at(pid)};
  return out;
}

bool Supervisor::RestartWorker(uint32_t id, const std::string& reason) {
  if (!options_.restart_workers || summary_.worker_restarts >= options_.max_restarts) return false;
  for (const auto& [pid, worker_id] : workers_) {
    if (worker_id != id) continue;
    if (stopping_.count(pid)) return false;
    spdlog::warn("{} (pid {}): {}; stopping it to restart it", WorkerRole(id), pid, reason);
    stopping_[pid] = {elapsed_s() + options_.worker_grace_s, reason};
    ::kill(pid, SIGTERM);
    return true;
  }
  return false;
}

void Supervisor::KillOverdueStops() {
  for (auto& [pid, request] : stopping_) {
    if (request.killed || elapsed_s() < request.kill_at_s) continue;
    spdlog::warn("worker pid {} did not stop within {:.0f} s of SIGTERM: killed", pid,
                 options_.worker_grace_s);
    ::kill(pid, SIGKILL);
    request.killed = true;
  }
}

std::string Supervisor::TakeLogName(pid_t pid) {
  const auto it = logs_.find(pid);
  if (it == logs_.end()) return "";
  std::string name = std::move(it->second);
  logs_.erase(it);
  return name;
}

void Supervisor::CleanSharedMemory(bool all_stopped) {
  if (!options_.clean_shared_memory) return;
  if (summary_.shm_cleaned < 0) summary_.shm_cleaned = 0;
  if (all_stopped) {
    summary_.shm_cleaned += shm_.Sweep();
    return;
  }
  // Every poll: a child killed right after making its files is seen too.
  if (learner_ > 0) shm_.Observe(learner_);
  if (dashboard_ > 0) shm_.Observe(dashboard_);
  for (const auto& [pid, id] : workers_) shm_.Observe(pid);
}

void Supervisor::ChildDied(pid_t pid) {
  if (options_.clean_shared_memory) shm_.Died(pid);
}

Summary Supervisor::Run(const RunHooks& hooks) {
  t0_ = clock_->NowS();
  if (std::string why; !options_.IsValid(&why)) {
    summary_.termination = Termination::kInvalidOptions;
    summary_.message = "invalid supervisor options: " + why;
    return summary_;
  }
  // The dashboard first, so that its page shows the run from the start.
  if (children_.dashboard) dashboard_ = Start(kDashboardRole, children_.dashboard());
  learner_ = Start(kLearnerRole, children_.learner(options_.resume));
  for (uint32_t id = 0; id < options_.workers; ++id) StartWorker(id);

  summary_.termination = Termination::kStopRequested;
  while (!(hooks.stop && hooks.stop->load())) {
    if (hooks.done && hooks.done()) {
      summary_.termination = Termination::kLearnerDone;
      break;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      if (!OnExit(pid, status)) break;
      continue;  // reap every child that ended before anything else
    }
    RestartDueWorkers();
    KillOverdueStops();
    CleanSharedMemory();
    if (hooks.on_poll) hooks.on_poll();
    clock_->SleepS(options_.poll_period_s);
  }
  if (hooks.on_stopping) hooks.on_stopping(summary_.termination);
  Shutdown(summary_.termination != Termination::kLearnerExited, hooks);
  CleanSharedMemory(/*all_stopped=*/true);
  summary_.message = std::string("run ended: ") + ToString(summary_.termination) + "; " +
                     std::to_string(summary_.worker_restarts) + " worker restarts, " +
                     std::to_string(summary_.learner_restarts) + " learner restarts";
  return summary_;
}

bool Supervisor::OnExit(pid_t pid, int status) {
  ChildDied(pid);
  if (pid == learner_) return OnLearnerExit(pid, status);
  if (pid == dashboard_) {  // training goes on without it
    spdlog::warn("the dashboard (pid {}) exited ({}); see {}", pid, DescribeStatus(status),
                 TakeLogName(pid));
    summary_.exits.push_back({kDashboardRole, pid, status, elapsed_s()});
    dashboard_ = -1;
    return true;
  }
  const auto worker = workers_.find(pid);
  if (worker == workers_.end()) return true;  // not started here (a browser)
  const uint32_t id = worker->second;
  workers_.erase(worker);
  worker_started_.erase(pid);
  summary_.exits.push_back({WorkerRole(id), pid, status, elapsed_s()});
  const auto stop = stopping_.find(pid);
  const bool requested = stop != stopping_.end();
  if (requested) {
    spdlog::warn("{} (pid {}) stopped ({}) to be restarted: {}; {}", WorkerRole(id), pid,
                 DescribeStatus(status), stop->second.reason, TakeLogName(pid));
    stopping_.erase(stop);
  } else {
    spdlog::warn("{} (pid {}) died ({}); {}", WorkerRole(id), pid, DescribeStatus(status),
                 TakeLogName(pid));
  }
  if (options_.restart_workers && summary_.worker_restarts < options_.max_restarts) {
    if (requested) ++summary_.stall_restarts;
    restart_at_[id] = elapsed_s() + options_.restart_delay_s;
  } else {
    summary_.workers_given_up.push_back(id);
  }
  return true;
}

bool Supervisor::OnLearnerExit(pid_t pid, int status) {
  summary_.exits.push_back({kLearnerRole, pid, status, elapsed_s()});
  TakeLogName(pid);
  learner_ = -1;
  if (WIFSIGNALED(status) && options_.restart_learner &&
      summary_.learner_restarts < options_.max_restarts) {
    spdlog::warn("learner (pid {}) died ({}): resuming it from its last checkpoint", pid,
                 DescribeStatus(status));
    learner_ = Start(kLearnerRole, children_.learner(true));
    ++summary_.learner_restarts;
    return true;
  }
  summary_.learner_status = status;
  summary_.termination = Termination::kLearnerExited;
  return false;
}

void Supervisor::RestartDueWorkers() {
  for (auto it = restart_at_.begin(); it != restart_at_.end();) {
    if (elapsed_s() < it->second) {
      ++it;
      continue;
    }
    StartWorker(it->first);
    ++summary_.worker_restarts;
    spdlog::info("worker {} restarted (pid {})", it->first, summary_.starts.back().pid);
    it = restart_at_.erase(it);
  }
}

void Supervisor::Shutdown(bool learner_running, const RunHooks& hooks) {
  std::map<pid_t, std::string> workers;
  for (const auto& [pid, id] : workers_) workers[pid] = WorkerRole(id);
  workers_.clear();
  worker_started_.clear();
  stopping_.clear();
  Stop(workers, options_.worker_grace_s);
  // Done, the learner waits for SIGTERM; stopped by a signal, it makes its final checkpoint and
  // evaluation now.
  if (learner_running && learner_ > 0) Stop({{learner_, kLearnerRole}}, options_.learner_grace_s);
  learner_ = -1;
  if (hooks.before_dashboard_stops) hooks.before_dashboard_stops(summary_.termination);
  if (dashboard_ > 0) Stop({{dashboard_, kDashboardRole}}, options_.dashboard_grace_s);
  dashboard_ = -1;
}

void Supervisor::Stop(std::map<pid_t, std::string> children, double grace_s) {
  for (const auto& [pid, role] : children) ::kill(pid, SIGTERM);
  const double t0 = clock_->NowS();
  while (!children.empty() && clock_->NowS() - t0 < grace_s) {
    // Each of these pids (not waitpid(-1): that could reap another child and miss these).
    for (auto it = children.begin(); it != children.end();) {
      int status = 0;
      const pid_t r = ::waitpid(it->first, &status, WNOHANG);
      if (r == it->first || (r < 0 && errno == ECHILD)) {
        ChildDied(it->first);
        summary_.exits.push_back({it->second, it->first, r == it->first ? status : -1, elapsed_s(),
                                  /*in_shutdown=*/true, /*killed=*/false});
        it = children.erase(it);
      } else {
        ++it;
      }
    }
    if (!children.empty()) clock_->SleepS(options_.stop_poll_period_s);
  }
  for (const auto& [pid, role] : children) {
    spdlog::warn("{} (pid {}) did not stop within {:.0f} s: killed", role, pid, grace_s);
    ::kill(pid, SIGKILL);
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, 0);
    ChildDied(pid);
    summary_.exits.push_back({role, pid, r == pid ? status : -1, elapsed_s(),
                              /*in_shutdown=*/true, /*killed=*/true});
  }
}

}  // namespace wingman::launch
