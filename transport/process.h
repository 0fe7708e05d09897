// Process helpers for `wingman launch` and the transport benchmark: start a child process with
// its output in a log file, read its memory and thread count from /proc, sample the machine's idle
// CPU, and remove the shared-memory segments that killed Fast DDS processes leave in /dev/shm.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace wingman::transport {

// fork + exec of argv[0] with stdout and stderr appended to `log_file` (empty: inherited).
// Throws std::runtime_error if fork fails; a failing exec makes the child exit with 127.
pid_t SpawnProcess(const std::vector<std::string>& argv, const std::string& log_file);

struct SpawnOptions {
  // setsid() in the child: its own session, hence its own scheduling group where the kernel
  // groups by session (CONFIG_SCHED_AUTOGROUP, /proc/sys/kernel/sched_autogroup_enabled): the
  // CPU is then shared between the groups first, and within each group between its threads.
  bool own_session = false;
  // prctl(PR_SET_PDEATHSIG): the signal the child gets when the parent dies (0: none), so that a
  // child outside the parent's process group does not outlive it. The kernel sends it when the
  // *thread* that forked exits, so SpawnProcess must be called from a thread that lives as long
  // as the parent (the launcher's main thread). It is set once the child's signal dispositions
  // are the defaults and its mask empty, survives the exec of a program without set-user-id or
  // capabilities, and a child exits at once if the parent died before prctl.
  // The child also gets WINGMAN_PARENT_PID (ParentWatch: the second line of defence).
  int parent_death_signal = 0;
  // Environment entries (NAME=VALUE) added to, or replacing, the parent's for the child.
  std::vector<std::string> env;
  // Nice value of the child, 0-19 (0: inherited). With own_session it is also written to
  // /proc/self/autogroup, the nice of the child's new scheduling group: where the kernel groups
  // by session, a task's own nice only weighs against the tasks of its group (sched(7)).
  int nice = 0;
  // CPUs the child may run on (sched_setaffinity; empty: the parent's).
  std::vector<int> cpus;
};
pid_t SpawnProcess(const std::vector<std::string>& argv, const std::string& log_file,
                   const SpawnOptions& options);

// The calling thread's CPU set split in two: `last`, its last k CPUs, and `rest`, the others.
// Both are empty when the set has k CPUs or fewer (nothing to split). `wingman launch` with
// launch.learner_cpus = k keeps the workers off `last`; the learner runs its training thread
// there alone and its other threads (Fast DDS's) on `rest`.
struct CpuSplit {
  std::vector<int> rest, last;
  bool empty() const { return last.empty(); }
};
CpuSplit SplitLastCpus(uint32_t k);
// sched_setaffinity of the calling thread only (threads it creates afterwards inherit the set);
// false if `cpus` is empty or the call fails.
bool PinCallingThread(const std::vector<int>& cpus);
// The CPUs thread `tid` of process `pid` may run on (/proc/PID/task/TID/status,
// Cpus_allowed_list); empty if it is gone.
std::vector<int> ThreadCpus(pid_t pid, pid_t tid);

struct ProcessUsage {
  double rss_mb = 0;  // VmRSS: counts every shared-library page the process touched in full
  double private_mb = 0;  // RssAnon: the process's own heap, stacks and anonymous maps
  double pss_mb = 0;      // proportional set size: shared pages divided among their users
  int threads = 0;
  double cpu_s = 0;  // user + system time so far
};
// From /proc/<pid>/status, smaps_rollup and stat; false if the process is gone.
bool ReadProcessUsage(pid_t pid, ProcessUsage* out);

// Machine-wide idle fraction between two samples of /proc/stat.
class IdleCpuMeter {
 public:
  IdleCpuMeter();
  double IdleFractionSinceStart() const;

 private:
  static bool Read(uint64_t* idle, uint64_t* total);
  uint64_t idle0_ = 0, total0_ = 0;
};

// Removes the Fast DDS shared-memory ports and segments (/dev/shm/fastrtps_*) that no live
// process holds, with `fastdds shm clean` (fastdds-tools); returns how many it removed, or -1 if
// the tool is missing or failed. Segments of live processes are never touched, but a segment of
// a process that died a moment ago is, while a reader may still hold descriptors into it: not
// for use beside running participants (DdsShmSweeper is).
int CleanDdsSharedMemory();

// Keeps the Fast DDS shared-memory segments of a launcher's dead children in place while the run
// lives, and removes the files (segments fastrtps_<hex>, ports fastrtps_portN, in /dev/shm) of its
// children once all of them have stopped, and nobody else's.
//
// Why: a writer pushes descriptors of its samples (segment, offset) into its readers' ports. In
// Fast DDS 2.9.1 a listener that pops a descriptor whose segment no longer exists throws before it
// takes the descriptor off the port, and retries it forever: its reader hears nothing more (fixed
// upstream in 2.12.1, "SHM transport: ignore non-existing segment on pop"). And every live
// participant that has a peer's segment mapped removes it itself about 5 s after the peer's lock
// (<segment>_el, a flock) is released, that is, after the peer died. A SIGKILLed worker whose last
// descriptors still waited in the learner's port therefore left the learner deaf to every worker.
//
// So Observe(pid) records the files whose lock a child holds open (those it created and the ports
// it listens on) and takes a duplicate of the child's descriptor of each of its segments' locks
// (pidfd_getfd): the flock belongs to that open file, which outlives the child, so the peers see
// the segment's owner as alive and keep the segment until Sweep. Ports are not held: Fast DDS
// recreates a dead listener's port, and the launcher never gives a dead process's participant id
// (its port numbers) to another. Sweep releases the held locks and removes the recorded files of
// the dead children, except any whose lock is held again. The constructor raises the process'
// soft descriptor limit to its hard limit (Debian's default soft limit of 1,024 would hold about
// 450 dead segments); the held locks stay under half the limit, and the rest are counted in
// hold_failures().
class DdsShmJanitor {
 public:
  explicit DdsShmJanitor(std::string dir = "/dev/shm");
  ~DdsShmJanitor();
  DdsShmJanitor(const DdsShmJanitor&) = delete;
  DdsShmJanitor& operator=(const DdsShmJanitor&) = delete;
  void Observe(pid_t pid);
  void Died(pid_t pid);
  // Releases the held locks and removes the recorded files of every dead child (call once no
  // child runs); returns how many segments and ports it removed.
  int Sweep();
  size_t owned(pid_t pid) const;  // files recorded for a live child
  size_t pending() const;         // files of dead children not removed yet
  size_t held() const { return held_.size(); }  // segment locks held for children
  // The locks that could not be duplicated (pidfd_getfd refused, or the descriptor limit near).
  size_t hold_failures() const { return hold_failures_; }

 private:
  void Hold(pid_t pid, int child_fd, const std::string& name);
  std::string dir_;
  std::map<pid_t, std::vector<std::string>> live_;  // child -> its files
  std::vector<std::string> dead_;                   // files of dead children
  std::map<std::string, int> held_;                 // segment -> the duplicate of its lock's descriptor
  size_t hold_failures_ = 0;
};

// The second line of defence against orphans, for a process started by SpawnProcess with a
// parent-death signal: a thread that sets `stop` as soon as the parent named by
// $WINGMAN_PARENT_PID is gone (the process was re-parented), whatever happened to the signal
// (delivered to an image that an exec replaced, or lost in a race), and that ends the process
// with std::_Exit(kOrphanExitStatus) if it is still running `grace_s` after that, or, with
// `any_stop`, after `stop` was set by anyone (a teardown stuck in a library).
inline constexpr const char* kParentPidVariable = "WINGMAN_PARENT_PID";
inline constexpr int kOrphanExitStatus = 3;
class ParentWatch {
 public:
  // `cpus`: where the watching thread runs (empty: the caller's CPUs); a learner keeps it off
  // the CPUs of its training thread (launch.learner_cpus).
  ParentWatch(std::atomic<bool>& stop, double grace_s, bool any_stop, const char* role,
              std::vector<int> cpus = {});
  ~ParentWatch();
  ParentWatch(const ParentWatch&) = delete;
  ParentWatch& operator=(const ParentWatch&) = delete;
  bool parent_gone() const { return parent_gone_; }

 private:
  void Run();
  std::atomic<bool>& stop_;
  const double grace_s_;
  const bool any_stop_;
  const std::string role_;
  const std::vector<int> cpus_;
  pid_t parent_ = 0;  // 0: no parent to watch
  std::atomic<bool> parent_gone_{false};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// The path of the running executable (/proc/self/exe).
std::string SelfExecutable();

// Program `name` in the running executable's folder: true if it is there and executable.
// `*path` is set either way (to `name` alone when /proc/self/exe cannot be read).
bool FindSiblingProgram(const std::string& name, std::string* path);

// Runs `program` with `argv` in this process's place (execv) unless `stop` is set. SIGINT and
// SIGTERM are blocked from the check of `stop` to the exec: a stop asked for before the check
// ends it here, and one that arrives later stays pending across the exec (the signal mask and
// pending signals are kept) for the new image's handler, which unblocks them once installed
// (UnblockStopSignals). Without the block, a SIGTERM caught just before the exec would set a flag
// that the exec throws away. `before_exec` runs right before the exec, the signals blocked.
// Returns only when `program` was not started (the signal mask restored): kStopped, or kFailed
// with errno set by execv.
enum class ExecOutcome { kStopped, kFailed };
ExecOutcome ExecUnlessStopped(const std::string& program, const std::vector<std::string>& argv,
                              const std::atomic<bool>& stop, const std::function<void()>& before_exec);
// Unblocks SIGINT and SIGTERM in the calling thread (those ExecUnlessStopped held back).
void UnblockStopSignals();

}  // namespace wingman::transport
