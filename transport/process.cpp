#include "transport/process.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

extern char** environ;

namespace wingman::transport {

pid_t SpawnProcess(const std::vector<std::string>& argv, const std::string& log_file) {
  return SpawnProcess(argv, log_file, SpawnOptions{});
}

pid_t SpawnProcess(const std::vector<std::string>& argv, const std::string& log_file,
                   const SpawnOptions& options) {
  if (argv.empty()) throw std::invalid_argument("SpawnProcess: empty argv");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  // The child's environment, made here: after fork only async-signal-safe calls are allowed.
  std::vector<std::string> added = options.env;
  if (options.parent_death_signal != 0) {
    added.push_back(std::string(kParentPidVariable) + "=" + std::to_string(parent));
  }
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    // A parent pid is only ever the spawning process's own: never handed down a generation.
    bool replaced = name == kParentPidVariable;
    for (const auto& a : added) replaced = replaced || a.substr(0, a.find('=')) == name;
    if (!replaced) env_text.push_back(entry);
  }
  env_text.insert(env_text.end(), added.begin(), added.end());
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + argv[0]);
  if (pid == 0) {
    // Child: default signal dispositions and no signal blocked (a mask is inherited across fork
    // and exec), so that the parent-death signal, set next, ends the child until the exec
    // instead of running a copy of the parent's handler; a member of the parent's process group
    // unless it asked for its own session.
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (options.parent_death_signal != 0) {
      ::prctl(PR_SET_PDEATHSIG, options.parent_death_signal);
      if (::getppid() != parent) std::_Exit(127);  // the parent died before prctl
    }
    if (options.own_session) ::setsid();
    if (options.nice > 0) {
      // Raw system calls only: the parent may have threads, so nothing that allocates or locks.
      if (options.own_session) {
        char text[8];
        const int len = std::snprintf(text, sizeof text, "%d", options.nice);
        const int fd = ::open("/proc/self/autogroup", O_WRONLY);
        if (fd >= 0) {  // absent without CONFIG_SCHED_AUTOGROUP
          (void)!::write(fd, text, static_cast<size_t>(len));
          ::close(fd);
        }
      }
      ::setpriority(PRIO_PROCESS, 0, options.nice);
    }
    PinCallingThread(options.cpus);  // no-op when empty; a system call, nothing allocated
    if (!log_file.empty()) {
      const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
        ::close(fd);
      }
    }
    ::execve(args[0], args.data(), envp.data());
    std::_Exit(127);
  }
  return pid;
}

ParentWatch::ParentWatch(std::atomic<bool>& stop, double grace_s, bool any_stop,
                         const char* role, std::vector<int> cpus)
    : stop_(stop), grace_s_(grace_s), any_stop_(any_stop), role_(role), cpus_(std::move(cpus)) {
  if (const char* text = std::getenv(kParentPidVariable); text && *text) {
    parent_ = static_cast<pid_t>(std::strtol(text, nullptr, 10));
    if (parent_ > 0 && ::getppid() != parent_) {  // gone already (before this image started)
      parent_gone_ = true;
      stop_ = true;
    }
  }
  thread_ = std::thread([this] { Run(); });
}

ParentWatch::~ParentWatch() {
  done_ = true;
  thread_.join();
}

void ParentWatch::Run() {
  using Clock = std::chrono::steady_clock;
  PinCallingThread(cpus_);  // no-op when empty
  Clock::time_point stop_seen{};
  bool stopping = false;
  while (!done_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (parent_ > 0 && !parent_gone_ && ::getppid() != parent_) {
      parent_gone_ = true;
      stop_ = true;
      std::fprintf(stderr, "%s: parent %d is gone: stopping\n", role_.c_str(), parent_);
    }
    if (!stopping && (any_stop_ ? stop_.load() : parent_gone_.load())) {
      stopping = true;
      stop_seen = Clock::now();
    }
    if (stopping && std::chrono::duration<double>(Clock::now() - stop_seen).count() > grace_s_) {
      std::fprintf(stderr, "%s: still running %.0f s after the stop: exiting now\n", role_.c_str(),
                   grace_s_);
      std::fflush(stderr);
      std::_Exit(kOrphanExitStatus);
    }
  }
}

CpuSplit SplitLastCpus(uint32_t k) {
  CpuSplit split;
  cpu_set_t mine;
  CPU_ZERO(&mine);
  if (k == 0 || ::sched_getaffinity(0, sizeof mine, &mine) != 0) return split;
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &mine)) cpus.push_back(c);
  }
  if (cpus.size() <= k) return split;
  split.last.assign(cpus.end() - k, cpus.end());
  split.rest.assign(cpus.begin(), cpus.end() - k);
  return split;
}

bool PinCallingThread(const std::vector<int>& cpus) {
  if (cpus.empty()) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int c : cpus) CPU_SET(c, &set);
  return ::sched_setaffinity(0, sizeof set, &set) == 0;  // 0: the calling thread
}

std::vector<int> ThreadCpus(pid_t pid, pid_t tid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/task/" + std::to_string(tid) +
                       "/status");
  std::string line;
  std::vector<int> cpus;
  while (std::getline(status, line)) {
    if (line.rfind("Cpus_allowed_list:", 0) != 0) continue;
    std::stringstream ss(line.substr(line.find(':') + 1));
    std::string range;
    while (std::getline(ss, range, ',')) {
      const size_t dash = range.find('-');
      const int a = std::stoi(range.substr(0, dash));
      const int b = dash == std::string::npos ? a : std::stoi(range.substr(dash + 1));
      for (int c = a; c <= b; ++c) cpus.push_back(c);
    }
  }
  return cpus;
}

bool ReadProcessUsage(pid_t pid, ProcessUsage* out) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  if (!status) return false;
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) out->rss_mb = std::stod(line.substr(6)) / 1024.0;  // kB
    if (line.rfind("RssAnon:", 0) == 0) out->private_mb = std::stod(line.substr(8)) / 1024.0;
    if (line.rfind("Threads:", 0) == 0) out->threads = std::stoi(line.substr(8));
  }
  std::ifstream rollup("/proc/" + std::to_string(pid) + "/smaps_rollup");
  while (std::getline(rollup, line)) {
    if (line.rfind("Pss:", 0) == 0) out->pss_mb = std::stod(line.substr(4)) / 1024.0;
  }
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');  // the command name may contain spaces
  if (close != std::string::npos) {
    std::istringstream rest(text.substr(close + 2));
    std::string field;
    uint64_t utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {  // fields 14 and 15: utime, stime
      if (i == 14) utime = std::stoull(field);
      if (i == 15) stime = std::stoull(field);
    }
    out->cpu_s = static_cast<double>(utime + stime) / ::sysconf(_SC_CLK_TCK);
  }
  return true;
}

bool IdleCpuMeter::Read(uint64_t* idle, uint64_t* total) {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  if (!(stat >> cpu) || cpu != "cpu") return false;
  uint64_t v = 0, sum = 0;
  for (int i = 0; i < 8 && stat >> v; ++i) {
    sum += v;
    if (i == 3 || i == 4) *idle += v;  // idle + iowait
  }
  *total = sum;
  return true;
}

IdleCpuMeter::IdleCpuMeter() { Read(&idle0_, &total0_); }

double IdleCpuMeter::IdleFractionSinceStart() const {
  uint64_t idle = 0, total = 0;
  if (!Read(&idle, &total) || total <= total0_) return 0;
  return static_cast<double>(idle - idle0_) / static_cast<double>(total - total0_);
}

int CleanDdsSharedMemory() {
  if (std::system("command -v fastdds >/dev/null 2>&1") != 0) return -1;
  // Prints "N zombie ports cleaned" and "M zombie segments cleaned"; live segments are kept.
  FILE* pipe = ::popen("fastdds shm clean 2>&1", "r");
  if (!pipe) return -1;
  int cleaned = 0;
  char line[512];
  while (std::fgets(line, sizeof(line), pipe)) {
    int n = 0;
    if (std::sscanf(line, "%d zombie", &n) == 1) cleaned += n;
  }
  return ::pclose(pipe) == 0 ? cleaned : -1;
}

DdsShmJanitor::DdsShmJanitor(std::string dir) : dir_(std::move(dir)) {
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur < limit.rlim_max) {
    limit.rlim_cur = limit.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &limit);  // on failure the lower limit stays, and is respected
  }
}

DdsShmJanitor::~DdsShmJanitor() {
  for (const auto& [name, fd] : held_) ::close(fd);
}

void DdsShmJanitor::Hold(pid_t pid, int child_fd, const std::string& name) {
  if (held_.count(name) != 0) return;
  // Keep well below the descriptor limit: a held lock per child start.
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      held_.size() + 64 > limit.rlim_cur / 2) {
    ++hold_failures_;
    return;
  }
  const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  if (pidfd < 0) {
    ++hold_failures_;
    return;
  }
  const int fd = static_cast<int>(::syscall(SYS_pidfd_getfd, pidfd, child_fd, 0));
  ::close(pidfd);
  if (fd < 0) {
    ++hold_failures_;
    return;
  }
  held_[name] = fd;  // pidfd_getfd sets FD_CLOEXEC: the launcher's other children do not get it
}

void DdsShmJanitor::Observe(pid_t pid) {
  const std::string prefix = dir_ + "/fastrtps_";
  std::vector<std::string>& files = live_[pid];
  std::error_code ec;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code link_ec;
    const std::string target = std::filesystem::read_symlink(fd.path(), link_ec).string();
    if (link_ec || target.rfind(prefix, 0) != 0 || target.size() < 3 ||
        target.compare(target.size() - 3, 3, "_el") != 0) {
      continue;
    }
    const std::string name = target.substr(dir_.size() + 1, target.size() - dir_.size() - 4);
    if (std::find(files.begin(), files.end(), name) != files.end()) continue;
    files.push_back(name);
    if (name.rfind("fastrtps_port", 0) != 0) {
      char* end = nullptr;
      const long child_fd = std::strtol(fd.path().filename().c_str(), &end, 10);
      if (end && *end == '\0' && child_fd >= 0) Hold(pid, static_cast<int>(child_fd), name);
    }
  }
}

void DdsShmJanitor::Died(pid_t pid) {
  const auto it = live_.find(pid);
  if (it == live_.end()) return;
  for (std::string& name : it->second) {
    if (std::find(dead_.begin(), dead_.end(), name) == dead_.end()) dead_.push_back(std::move(name));
  }
  live_.erase(it);
}

size_t DdsShmJanitor::owned(pid_t pid) const {
  const auto it = live_.find(pid);
  return it == live_.end() ? 0 : it->second.size();
}

size_t DdsShmJanitor::pending() const { return dead_.size(); }

int DdsShmJanitor::Sweep() {
  int removed = 0;
  std::error_code ec;
  for (const std::string& name : dead_) {
    if (const auto h = held_.find(name); h != held_.end()) {
      ::close(h->second);  // the last descriptor of the dead child's lock: the flock goes with it
      held_.erase(h);
    }
    const std::string data = dir_ + "/" + name, lock = data + "_el";
    const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;  // gone already
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // held by nobody: not in use again
      std::filesystem::remove(data, ec);
      std::filesystem::remove(lock, ec);
      if (name.rfind("fastrtps_port", 0) == 0) std::filesystem::remove(dir_ + "/sem." + name + "_mutex", ec);
      ++removed;
      ::flock(fd, LOCK_UN);
    }
    ::close(fd);
  }
  dead_.clear();
  return removed;
}

std::string SelfExecutable() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
  return std::string(buf, n);
}

bool FindSiblingProgram(const std::string& name, std::string* path) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path program = self.parent_path() / name;
  *path = program.string();
  return !ec && ::access(program.c_str(), X_OK) == 0;
}

namespace {

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

ExecOutcome ExecUnlessStopped(const std::string& program, const std::vector<std::string>& argv,
                              const std::atomic<bool>& stop, const std::function<void()>& before_exec) {
  const sigset_t stop_signals = StopSignals();
  sigset_t previous;
  ::sigprocmask(SIG_BLOCK, &stop_signals, &previous);
  if (stop) {
    ::sigprocmask(SIG_SETMASK, &previous, nullptr);
    return ExecOutcome::kStopped;
  }
  if (before_exec) before_exec();
  std::vector<std::string> args = argv;
  std::vector<char*> c_argv;
  for (std::string& a : args) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  ::execv(program.c_str(), c_argv.data());
  const int exec_errno = errno;
  ::sigprocmask(SIG_SETMASK, &previous, nullptr);
  errno = exec_errno;
  return ExecOutcome::kFailed;
}

void UnblockStopSignals() {
  const sigset_t stop_signals = StopSignals();
  ::sigprocmask(SIG_UNBLOCK, &stop_signals, nullptr);
}

}  // namespace wingman::transport
