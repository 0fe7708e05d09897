// The supervisor of a distributed run: starts the learner, N workers and an optional dashboard as
// child processes, restarts those that die, and stops them all at the end, in order.
//
//   - A worker that dies (any exit) is restarted restart_delay_s later, while the run has made
//     fewer than max_restarts worker restarts; otherwise it stays dead ("given up").
//   - A worker alive but of no use (the learner reports it stalled: launch/stall_watch.h) is
//     stopped on request (RestartWorker: SIGTERM, SIGKILL after worker_grace_s) and then
//     restarted the same way, with the same id.
//   - A learner killed by a signal (SIGKILL, OOM, a crash) is restarted resuming from its newest
//     checkpoint, while it has had fewer than max_restarts restarts. An exit status is the
//     learner's own verdict (done, bad input, an error that would repeat): the run ends.
//   - The run ends when the stop flag is set (a signal), when `done` holds (the learner finished
//     and waits to be stopped), or when the learner ends by itself.
//   - Shutdown: the workers first, while the learner's readers are still there (Fast DDS 2.9.1 can
//     deadlock a writer whose reader leaves mid-write), then the learner, then the dashboard. Each
//     gets SIGTERM, then SIGKILL if it has not exited within its grace. Between the learner and
//     the dashboard, the before_dashboard_stops hook runs (the launcher flies the test tiers
//     there, so that the dashboard shows them).
//   - Every child is started with the parent-death signal its ChildSpec asks for, so that none
//     outlives a supervisor that is itself killed; Run() reaps every child it started.
//
// Run() polls with waitpid(-1), so it reaps every child of the process: children it did not start
// (a browser opened by a hook) are reaped and ignored. Start children only from the thread that
// calls Run(): the kernel sends the parent-death signal when the thread that forked exits.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "transport/process.h"

namespace wingman::launch {

// Seconds on a monotonic clock, and sleeping on that clock. A launch uses SteadyClock; tests use
// a clock whose time moves only by SleepS, so that delays and graces are counted, not timed.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double NowS() = 0;
  virtual void SleepS(double seconds) = 0;
};

class SteadyClock final : public Clock {
 public:
  double NowS() override;
  void SleepS(double seconds) override;
};

// One child process: its command line, its log file (stdout and stderr appended) and how it runs.
struct ChildSpec {
  std::vector<std::string> argv;
  std::string log_file;
  transport::SpawnOptions spawn;
};

// The children's command lines, asked for at every start (each start may differ: a new DDS
// participant id, --resume for a restarted learner).
struct ChildFactory {
  std::function<ChildSpec(bool resume)> learner;  // resume: continue from the newest checkpoint
  std::function<ChildSpec(uint32_t id)> worker;   // id in [0, workers)
  std::function<ChildSpec()> dashboard;           // empty: no dashboard
};

struct SupervisorOptions {
  uint32_t workers = 1;          // worker processes, ids 0 .. workers - 1
  bool resume = false;           // the first learner resumes the run as well
  bool restart_workers = true;   // launch.restart_workers: restart a worker that dies
  uint32_t max_restarts = 100;   // launch.max_restarts: worker restarts per run; learner restarts
  double restart_delay_s = 0.5;  // launch.restart_delay_s: from a worker's death to its restart
  bool restart_learner = true;   // launch.restart_learner: restart a killed learner, resuming
  double poll_period_s = 0.1;    // how often the children and `done` are looked at
  double stop_poll_period_s = 0.05;  // how often a stopping child is looked at
  double worker_grace_s = 10;        // SIGTERM to SIGKILL, workers
  double learner_grace_s = 600;      // SIGTERM to SIGKILL, learner: its final evaluation takes time
  double dashboard_grace_s = 10;     // SIGTERM to SIGKILL, dashboard
  // Remove the Fast DDS shared-memory files of the children (transport::DdsShmJanitor) once all
  // of them have stopped.
  bool clean_shared_memory = true;

  bool IsValid(std::string* why) const;
};

enum class Termination {
  kLearnerDone,     // `done` held: the learner finished its run
  kStopRequested,   // the stop flag was set
  kLearnerExited,   // the learner ended by itself and was not restarted
  kInvalidOptions,  // nothing was started
};
const char* ToString(Termination termination);

// Role names, as the log messages show them.
inline constexpr const char* kLearnerRole = "learner";
inline constexpr const char* kDashboardRole = "the dashboard";
std::string WorkerRole(uint32_t id);  // "worker 3"

struct ChildStart {
  std::string role;
  pid_t pid = -1;
  double at_s = 0;  // on the supervisor's clock
};

struct ChildExit {
  std::string role;
  pid_t pid = -1;
  int status = -1;           // waitpid status; -1: reaped by someone else
  double at_s = 0;           // on the supervisor's clock
  bool in_shutdown = false;  // stopped by the supervisor at the end of the run
  bool killed = false;       // SIGKILLed in the shutdown: not exited within its grace
};

struct Summary {
  Termination termination = Termination::kInvalidOptions;
  std::string message;
  int learner_status = -1;  // the learner's waitpid status when it ended the run (kLearnerExited)
  uint64_t worker_restarts = 0;
  uint64_t stall_restarts = 0;  // workers stopped on request to be restarted (RestartWorker)
  uint64_t learner_restarts = 0;
  std::vector<uint32_t> workers_given_up;  // died and not restarted (restart_workers, max_restarts)
  std::vector<ChildStart> starts;          // every child started, in order
  std::vector<ChildExit> exits;            // every child reaped, in order
  int shm_cleaned = -1;  // shared-memory segments and ports of dead children removed; -1: off
};

// How a waitpid status reads in a log: "signal 9", "exit status 1".
std::string DescribeStatus(int status);

struct RunHooks {
  const std::atomic<bool>* stop = nullptr;       // set (by a signal handler): stop the run
  std::function<bool()> done;                    // the learner finished: stop the run
  std::function<void()> on_poll;                 // every poll in which no child ended
  std::function<void(Termination)> on_stopping;  // once, before the shutdown begins
  // Once, when the workers and the learner have stopped and the dashboard (if any) still runs.
  std::function<void(Termination)> before_dashboard_stops;
};

class Supervisor {
 public:
  // `clock`: nullptr for a SteadyClock; else it must outlive the supervisor.
  Supervisor(SupervisorOptions options, ChildFactory children, Clock* clock = nullptr);

  // Starts the dashboard, the learner and the workers (in that order), supervises them until the
  // run ends, stops them and returns what happened. Call once.
  Summary Run(const RunHooks& hooks);

  // While Run() runs (from the hooks):
  const Summary& summary_so_far() const { return summary_; }
  // Stops worker `id` so that it is restarted with the same id (the normal restart path, counted
  // in worker_restarts and stall_restarts); `reason` is logged. SIGTERM now, SIGKILL if it has
  // not exited within worker_grace_s (a stopped or hung process). False, doing nothing, when the
  // worker is not running, is being stopped already, or would not be restarted
  // (restart_workers, max_restarts).
  bool RestartWorker(uint32_t id, const std::string& reason);
  struct RunningWorker {
    pid_t pid = -1;
    double started_s = 0;  // on the supervisor's clock (elapsed_s)
  };
  std::map<uint32_t, RunningWorker> running_workers() const;
  uint64_t worker_restarts() const { return summary_.worker_restarts; }
  bool dashboard_running() const { return dashboard_ > 0; }
  double elapsed_s() const;

 private:
  pid_t Start(const std::string& role, const ChildSpec& spec);
  void StartWorker(uint32_t id);
  // A child ended: false when the run ends with it.
  bool OnExit(pid_t pid, int status);
  bool OnLearnerExit(pid_t pid, int status);
  void RestartDueWorkers();
  void KillOverdueStops();  // SIGKILL to workers asked to stop worker_grace_s ago
  void Shutdown(bool learner_running, const RunHooks& hooks);
  // SIGTERM to each, up to `grace_s` for them to exit, then SIGKILL. Waits for these pids only.
  void Stop(std::map<pid_t, std::string> children, double grace_s);
  // The janitor's pass: records the live children's shared-memory files (every poll); with
  // all_stopped, removes those of every child.
  void CleanSharedMemory(bool all_stopped = false);
  void ChildDied(pid_t pid);
  std::string TakeLogName(pid_t pid);  // the child's log file for messages, forgotten after

  const SupervisorOptions options_;
  const ChildFactory children_;
  SteadyClock steady_;
  Clock* const clock_;
  double t0_ = 0;
  Summary summary_;
  pid_t learner_ = -1;
  pid_t dashboard_ = -1;
  std::map<pid_t, uint32_t> workers_;      // live worker pid -> id
  std::map<pid_t, double> worker_started_;  // live worker pid -> when it was started
  struct StopRequest {
    double kill_at_s = 0;
    std::string reason;
    bool killed = false;
  };
  std::map<pid_t, StopRequest> stopping_;  // workers asked to stop for a restart
  std::map<uint32_t, double> restart_at_;  // worker id -> when to restart it
  std::map<pid_t, std::string> logs_;      // live child pid -> its log file, for messages
  transport::DdsShmJanitor shm_;
};

}  // namespace wingman::launch
