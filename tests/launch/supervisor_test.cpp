// The supervisor with real child processes: /bin/sh scripts that exit, crash with a signal, or
// ignore SIGTERM. The supervisor runs on StepClock, whose time moves only when the supervisor
// sleeps on it, so that delays and graces are counted in the supervisor's own steps and the
// tests assert order and counts, never how long anything took.
#include "launch/supervisor.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace wingman::launch {
namespace {

namespace fs = std::filesystem;

// Time moves by SleepS only; each sleep yields the CPU briefly so that the children run.
class StepClock final : public Clock {
 public:
  double NowS() override { return now_s_; }
  void SleepS(double seconds) override {
    now_s_ += seconds;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }

 private:
  double now_s_ = 1000;
};

ChildSpec Shell(const std::string& script) {
  ChildSpec spec{{"/bin/sh", "-c", script}, "", {}};
  spec.spawn.parent_death_signal = SIGTERM;
  return spec;
}

const char* kSleeper = "exec sleep 1000";

SupervisorOptions TestOptions(uint32_t workers) {
  SupervisorOptions o;
  o.workers = workers;
  o.clean_shared_memory = false;  // not this test's business, and it is the machine's
  o.worker_grace_s = 60;          // on StepClock: 1200 stop polls, far more than a SIGTERM takes
  o.learner_grace_s = 60;
  o.dashboard_grace_s = 60;
  return o;
}

std::vector<ChildExit> ExitsOf(const Summary& s, const std::string& role, bool in_shutdown) {
  std::vector<ChildExit> out;
  for (const auto& e : s.exits) {
    if (e.role == role && e.in_shutdown == in_shutdown) out.push_back(e);
  }
  return out;
}

std::vector<ChildStart> StartsOf(const Summary& s, const std::string& role) {
  std::vector<ChildStart> out;
  for (const auto& st : s.starts) {
    if (st.role == role) out.push_back(st);
  }
  return out;
}

// Every child the supervisor started was reaped by it: none is left, not even as a zombie.
void ExpectNothingOutlived(const Summary& s) {
  ASSERT_EQ(s.starts.size(), s.exits.size());
  for (const auto& st : s.starts) {
    errno = 0;
    EXPECT_EQ(::kill(st.pid, 0), -1) << st.role << " (pid " << st.pid << ") is still there";
    EXPECT_EQ(errno, ESRCH) << st.role;
  }
}

TEST(Supervisor, ACrashedWorkerIsRestartedUpToMaxRestartsThenGivenUp) {
  StepClock clock;
  SupervisorOptions o = TestOptions(2);
  o.max_restarts = 3;
  ChildFactory children;
  children.learner = [](bool) { return Shell(kSleeper); };
  // Worker 0 crashes (SIGKILL) at every start; worker 1 runs until stopped.
  children.worker = [](uint32_t id) { return Shell(id == 0 ? "kill -KILL $$" : kSleeper); };
  Supervisor supervisor(o, children, &clock);
  RunHooks hooks;
  hooks.done = [&] { return !supervisor.summary_so_far().workers_given_up.empty(); };
  const Summary s = supervisor.Run(hooks);

  EXPECT_EQ(s.termination, Termination::kLearnerDone);
  EXPECT_EQ(s.worker_restarts, 3u);
  EXPECT_EQ(s.learner_restarts, 0u);
  EXPECT_EQ(s.workers_given_up, std::vector<uint32_t>{0});
  EXPECT_EQ(StartsOf(s, "worker 0").size(), 4u);  // the first start and 3 restarts
  const auto crashes = ExitsOf(s, "worker 0", /*in_shutdown=*/false);
  ASSERT_EQ(crashes.size(), 4u);
  for (const auto& e : crashes) {
    ASSERT_TRUE(WIFSIGNALED(e.status));
    EXPECT_EQ(WTERMSIG(e.status), SIGKILL);
  }
  EXPECT_EQ(StartsOf(s, "worker 1").size(), 1u);
  EXPECT_EQ(ExitsOf(s, "worker 1", /*in_shutdown=*/true).size(), 1u);
  ExpectNothingOutlived(s);
}

TEST(Supervisor, AWorkerThatExitsIsGivenUpAtOnceWithoutRestarts) {
  StepClock clock;
  SupervisorOptions o = TestOptions(1);
  o.restart_workers = false;
  ChildFactory children;
  children.learner = [](bool) { return Shell(kSleeper); };
  children.worker = [](uint32_t) { return Shell("exit 4"); };
  Supervisor supervisor(o, children, &clock);
  RunHooks hooks;
  hooks.done = [&] { return !supervisor.summary_so_far().workers_given_up.empty(); };
  const Summary s = supervisor.Run(hooks);

  EXPECT_EQ(s.worker_restarts, 0u);
  EXPECT_EQ(StartsOf(s, "worker 0").size(), 1u);
  const auto exits = ExitsOf(s, "worker 0", false);
  ASSERT_EQ(exits.size(), 1u);
  ASSERT_TRUE(WIFEXITED(exits[0].status));
  EXPECT_EQ(WEXITSTATUS(exits[0].status), 4);
  ExpectNothingOutlived(s);
}

// A worker that exits is restarted at the first poll at or after its death + restart_delay_s
// on the supervisor's clock: not before, and not a poll later.
TEST(Supervisor, AWorkerIsRestartedOnceItsRestartDelayHasPassed) {
  StepClock clock;
  SupervisorOptions o = TestOptions(1);
  o.restart_delay_s = 2.5;
  o.poll_period_s = 0.1;
  int starts = 0;
  ChildFactory children;
  children.learner = [](bool) { return Shell(kSleeper); };
  children.worker = [&](uint32_t) { return Shell(starts++ == 0 ? "exit 1" : kSleeper); };
  std::atomic<bool> stop{false};
  Supervisor supervisor(o, children, &clock);
  RunHooks hooks;
  hooks.stop = &stop;
  hooks.on_poll = [&] {
    if (supervisor.worker_restarts() == 1) stop = true;
  };
  const Summary s = supervisor.Run(hooks);

  EXPECT_EQ(s.termination, Termination::kStopRequested);
  const auto worker_starts = StartsOf(s, "worker 0");
  const auto deaths = ExitsOf(s, "worker 0", false);
  ASSERT_EQ(worker_starts.size(), 2u);
  ASSERT_EQ(deaths.size(), 1u);
  // A child that exits before the supervisor's first poll dies on the step it started on.
  EXPECT_LE(worker_starts[0].at_s, deaths[0].at_s);
  EXPECT_GE(worker_starts[1].at_s, deaths[0].at_s + o.restart_delay_s);
  EXPECT_LT(worker_starts[1].at_s, deaths[0].at_s + o.restart_delay_s + o.poll_period_s + 1e-9);
  ExpectNothingOutlived(s);
}

// The order of the shutdown: every worker, then the learner, then the before_dashboard_stops
// hook, then the dashboard, each by SIGTERM.
TEST(Supervisor, StopsTheWorkersThenTheLearnerThenTheDashboard) {
  StepClock clock;
  ChildFactory children;
  children.learner = [](bool) { return Shell(kSleeper); };
  children.worker = [](uint32_t) { return Shell(kSleeper); };
  children.dashboard = [] { return Shell(kSleeper); };
  std::atomic<bool> stop{false};
  Supervisor supervisor(TestOptions(3), children, &clock);
  RunHooks hooks;
  hooks.stop = &stop;
  std::vector<Termination> stopping;
  hooks.on_poll = [&] { stop = true; };
  hooks.on_stopping = [&](Termination t) { stopping.push_back(t); };
  // What has exited when the hook runs: the workers and the learner, not the dashboard.
  std::vector<std::string> exited_at_hook;
  std::vector<Termination> at_hook;
  bool dashboard_up_at_hook = false;
  hooks.before_dashboard_stops = [&](Termination t) {
    at_hook.push_back(t);
    for (const auto& e : supervisor.summary_so_far().exits) exited_at_hook.push_back(e.role);
    dashboard_up_at_hook = supervisor.dashboard_running();
  };
  const Summary s = supervisor.Run(hooks);

  EXPECT_EQ(s.termination, Termination::kStopRequested);
  EXPECT_EQ(stopping, std::vector<Termination>{Termination::kStopRequested});
  EXPECT_EQ(at_hook, std::vector<Termination>{Termination::kStopRequested});
  ASSERT_EQ(exited_at_hook.size(), 4u);
  EXPECT_EQ(exited_at_hook.back(), kLearnerRole);
  std::sort(exited_at_hook.begin(), exited_at_hook.end() - 1);
  EXPECT_EQ(exited_at_hook,
            (std::vector<std::string>{"worker 0", "worker 1", "worker 2", kLearnerRole}));
  EXPECT_TRUE(dashboard_up_at_hook);
  // Started: the dashboard, the learner, the workers.
  ASSERT_EQ(s.starts.size(), 5u);
  EXPECT_EQ(s.starts[0].role, kDashboardRole);
  EXPECT_EQ(s.starts[1].role, kLearnerRole);
  EXPECT_EQ(s.starts[2].role, "worker 0");
  ASSERT_EQ(s.exits.size(), 5u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(s.exits[i].role.rfind("worker ", 0), 0u) << i << ": " << s.exits[i].role;
  }
  EXPECT_EQ(s.exits[3].role, kLearnerRole);
  EXPECT_EQ(s.exits[4].role, kDashboardRole);
  for (const auto& e : s.exits) {
    EXPECT_TRUE(e.in_shutdown) << e.role;
    EXPECT_FALSE(e.killed) << e.role;
    ASSERT_TRUE(WIFSIGNALED(e.status)) << e.role;
    EXPECT_EQ(WTERMSIG(e.status), SIGTERM) << e.role;
  }
  ExpectNothingOutlived(s);
}

// One worker that ignores SIGTERM and touches `ready` once it runs (the disposition "ignored"
// survives the exec: sleep ignores SIGTERM too), a learner that sleeps, a 5 s worker grace.
struct SigtermIgnoringWorker {
  explicit SigtermIgnoringWorker(const std::string& name)
      : ready(fs::path(::testing::TempDir()) / (name + "-" + std::to_string(::getpid()))),
        o(TestOptions(1)) {
    fs::remove(ready);
    o.worker_grace_s = 5;
    children.learner = [](bool) { return Shell(kSleeper); };
    children.worker = [file = ready.string()](uint32_t) {
      return Shell("trap '' TERM; touch '" + file + "'; exec sleep 1000");
    };
  }
  ~SigtermIgnoringWorker() { fs::remove(ready); }
  fs::path ready;
  SupervisorOptions o;
  ChildFactory children;
};

TEST(Supervisor, AChildThatIgnoresSigtermIsKilledAfterItsGrace) {
  StepClock clock;
  SigtermIgnoringWorker setup("supervisor-ready");
  const fs::path& ready = setup.ready;
  const SupervisorOptions& o = setup.o;
  std::atomic<bool> stop{false};
  Supervisor supervisor(o, setup.children, &clock);
  RunHooks hooks;
  hooks.stop = &stop;
  double stop_at = 0;
  hooks.on_poll = [&] {
    if (stop || !fs::exists(ready)) return;
    stop = true;
    stop_at = supervisor.elapsed_s();
  };
  const Summary s = supervisor.Run(hooks);

  ASSERT_EQ(s.exits.size(), 2u);
  EXPECT_EQ(s.exits[0].role, "worker 0");
  EXPECT_TRUE(s.exits[0].killed);
  ASSERT_TRUE(WIFSIGNALED(s.exits[0].status));
  EXPECT_EQ(WTERMSIG(s.exits[0].status), SIGKILL);
  // SIGKILLed once the grace had passed on the supervisor's clock.
  EXPECT_GE(s.exits[0].at_s, stop_at + o.worker_grace_s);
  EXPECT_EQ(s.exits[1].role, kLearnerRole);
  EXPECT_FALSE(s.exits[1].killed);
  ExpectNothingOutlived(s);
}

// A worker asked to restart (the learner reported it stalled) gets SIGTERM and is started again
// with its id through the normal restart path; the others are left alone.
TEST(Supervisor, AWorkerAskedToRestartIsStoppedAndStartedAgainWithItsId) {
  StepClock clock;
  SupervisorOptions o = TestOptions(2);
  ChildFactory children;
  children.learner = [](bool) { return Shell(kSleeper); };
  children.worker = [](uint32_t) { return Shell(kSleeper); };
  Supervisor supervisor(o, children, &clock);
  RunHooks hooks;
  bool asked = false, asked_twice = true;
  pid_t first = -1;
  hooks.on_poll = [&] {
    if (asked) return;
    const auto running = supervisor.running_workers();
    ASSERT_EQ(running.size(), 2u);
    first = running.at(1).pid;
    asked = supervisor.RestartWorker(1, "a test asks for it");
    asked_twice = supervisor.RestartWorker(1, "again");  // already being stopped
  };
  hooks.done = [&] { return StartsOf(supervisor.summary_so_far(), "worker 1").size() == 2; };
  const Summary s = supervisor.Run(hooks);

  EXPECT_TRUE(asked);
  EXPECT_FALSE(asked_twice);
  EXPECT_EQ(s.worker_restarts, 1u);
  EXPECT_EQ(s.stall_restarts, 1u);
  const auto stopped = ExitsOf(s, "worker 1", /*in_shutdown=*/false);
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_EQ(stopped[0].pid, first);
  ASSERT_TRUE(WIFSIGNALED(stopped[0].status));
  EXPECT_EQ(WTERMSIG(stopped[0].status), SIGTERM);
  EXPECT_EQ(StartsOf(s, "worker 0").size(), 1u);
  EXPECT_TRUE(ExitsOf(s, "worker 0", /*in_shutdown=*/false).empty());
  ExpectNothingOutlived(s);
}

// A worker that does not end on SIGTERM (stopped by SIGSTOP, hung, or ignoring it) is SIGKILLed
// once worker_grace_s has passed on the supervisor's clock, then restarted.
TEST(Supervisor, AWorkerAskedToRestartThatIgnoresSigtermIsKilledAfterItsGrace) {
  StepClock clock;
  SigtermIgnoringWorker setup("supervisor-stall");
  const fs::path& ready = setup.ready;
  const SupervisorOptions& o = setup.o;
  Supervisor supervisor(o, setup.children, &clock);
  RunHooks hooks;
  double asked_at = -1;
  hooks.on_poll = [&] {
    if (asked_at >= 0 || !fs::exists(ready)) return;
    ASSERT_TRUE(supervisor.RestartWorker(0, "a test asks for it"));
    asked_at = supervisor.elapsed_s();
  };
  hooks.done = [&] { return StartsOf(supervisor.summary_so_far(), "worker 0").size() == 2; };
  const Summary s = supervisor.Run(hooks);

  const auto stopped = ExitsOf(s, "worker 0", /*in_shutdown=*/false);
  ASSERT_EQ(stopped.size(), 1u);
  ASSERT_TRUE(WIFSIGNALED(stopped[0].status));
  EXPECT_EQ(WTERMSIG(stopped[0].status), SIGKILL);
  EXPECT_GE(stopped[0].at_s, asked_at + o.worker_grace_s);
  EXPECT_EQ(s.worker_restarts, 1u);
  EXPECT_EQ(s.stall_restarts, 1u);
  ExpectNothingOutlived(s);
}

TEST(Supervisor, NoRestartIsAskedForWithoutRestartWorkers) {
  StepClock clock;
  SupervisorOptions o = TestOptions(1);
  o.restart_workers = false;
  ChildFactory children;
  children.learner = [](bool) { return Shell(kSleeper); };
  children.worker = [](uint32_t) { return Shell(kSleeper); };
  Supervisor supervisor(o, children, &clock);
  RunHooks hooks;
  bool asked = true;
  int polls = 0;
  hooks.on_poll = [&] {
    if (polls++ == 0) asked = supervisor.RestartWorker(0, "a test asks for it");
  };
  hooks.done = [&] { return polls > 3; };
  const Summary s = supervisor.Run(hooks);
  EXPECT_FALSE(asked);
  EXPECT_EQ(s.worker_restarts, 0u);
  EXPECT_TRUE(ExitsOf(s, "worker 0", /*in_shutdown=*/false).empty());
  ExpectNothingOutlived(s);
}

// A learner killed by a signal is restarted resuming; a learner that exits ends the run, and the
// workers are stopped (the learner is not waited for a second time).
TEST(Supervisor, AKilledLearnerIsResumedAndALearnerThatExitsEndsTheRun) {
  StepClock clock;
  std::vector<bool> resumed;
  ChildFactory children;
  children.learner = [&](bool resume) {
    resumed.push_back(resume);
    return Shell(resumed.size() == 1 ? "kill -KILL $$" : "exit 2");
  };
  children.worker = [](uint32_t) { return Shell(kSleeper); };
  Supervisor supervisor(TestOptions(2), children, &clock);
  const Summary s = supervisor.Run(RunHooks{});

  EXPECT_EQ(s.termination, Termination::kLearnerExited);
  EXPECT_EQ(resumed, (std::vector<bool>{false, true}));
  EXPECT_EQ(s.learner_restarts, 1u);
  ASSERT_TRUE(WIFEXITED(s.learner_status));
  EXPECT_EQ(WEXITSTATUS(s.learner_status), 2);
  EXPECT_EQ(ExitsOf(s, kLearnerRole, /*in_shutdown=*/false).size(), 2u);
  EXPECT_TRUE(ExitsOf(s, kLearnerRole, /*in_shutdown=*/true).empty());
  EXPECT_EQ(ExitsOf(s, "worker 0", true).size(), 1u);
  EXPECT_EQ(ExitsOf(s, "worker 1", true).size(), 1u);
  ExpectNothingOutlived(s);
}

TEST(Supervisor, AKilledLearnerIsNotRestartedWithoutRestartLearner) {
  StepClock clock;
  SupervisorOptions o = TestOptions(1);
  o.restart_learner = false;
  ChildFactory children;
  children.learner = [](bool) { return Shell("kill -KILL $$"); };
  children.worker = [](uint32_t) { return Shell(kSleeper); };
  const Summary s = Supervisor(o, children, &clock).Run(RunHooks{});

  EXPECT_EQ(s.termination, Termination::kLearnerExited);
  EXPECT_EQ(s.learner_restarts, 0u);
  ASSERT_TRUE(WIFSIGNALED(s.learner_status));
  EXPECT_EQ(WTERMSIG(s.learner_status), SIGKILL);
  ExpectNothingOutlived(s);
}

TEST(Supervisor, InvalidOptionsStartNothing) {
  SupervisorOptions o = TestOptions(1);
  o.poll_period_s = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("poll_period_s"), std::string::npos);
  int asked = 0;
  ChildFactory children;
  children.learner = [&](bool) { return ++asked, Shell(kSleeper); };
  children.worker = [&](uint32_t) { return ++asked, Shell(kSleeper); };
  const Summary s = Supervisor(o, children).Run(RunHooks{});
  EXPECT_EQ(s.termination, Termination::kInvalidOptions);
  EXPECT_NE(s.message.find("poll_period_s"), std::string::npos);
  EXPECT_EQ(asked, 0);
  EXPECT_TRUE(s.starts.empty());
}

// Polls `done` until it holds; false after about 30 s (a bound against hanging, not a timing test).
template <class F>
bool WaitFor(F done) {
  for (int i = 0; i < 3000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

// The supervisor itself SIGKILLed (it can stop nothing then): every child gets its parent-death
// signal from the kernel and ends. The children are running their script (so their parent-death
// signal is set: a child whose parent dies before that exits at once, status 127) before the
// supervisor is killed. This process is made the orphans' reaper (PR_SET_CHILD_SUBREAPER), so
// it sees how each of them ended.
TEST(Supervisor, NothingOutlivesAKilledSupervisor) {
  const fs::path ready_dir =
      fs::path(::testing::TempDir()) / ("supervisor-killed-" + std::to_string(::getpid()));
  fs::remove_all(ready_dir);
  fs::create_directories(ready_dir);
  const std::string script = "touch '" + ready_dir.string() + "'/$$; exec sleep 1000";
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int pipe_fds[2];
  ASSERT_EQ(::pipe2(pipe_fds, O_CLOEXEC), 0);  // not inherited by the supervisor's children
  const pid_t supervisor_pid = ::fork();
  ASSERT_GE(supervisor_pid, 0);
  if (supervisor_pid == 0) {  // the supervisor: reports its children's pids, then supervises
    ::close(pipe_fds[0]);
    ChildFactory children;
    children.learner = [&](bool) { return Shell(script); };
    children.worker = [&](uint32_t) { return Shell(script); };
    children.dashboard = [&] { return Shell(script); };
    Supervisor supervisor(TestOptions(2), children);
    RunHooks hooks;
    bool reported = false;
    hooks.on_poll = [&] {
      if (reported) return;
      for (const auto& st : supervisor.summary_so_far().starts) {
        (void)!::write(pipe_fds[1], &st.pid, sizeof st.pid);
      }
      ::close(pipe_fds[1]);
      reported = true;
    };
    supervisor.Run(hooks);
    std::_Exit(0);
  }
  ::close(pipe_fds[1]);
  std::vector<pid_t> children;
  pid_t pid = 0;
  while (children.size() < 4 &&  // dashboard, learner, 2 workers
         ::read(pipe_fds[0], &pid, sizeof pid) == static_cast<ssize_t>(sizeof pid)) {
    children.push_back(pid);
  }
  ::close(pipe_fds[0]);
  ASSERT_EQ(children.size(), 4u);
  const bool all_ready = WaitFor([&] {
    for (const pid_t child : children) {
      if (!fs::exists(ready_dir / std::to_string(child))) return false;
    }
    return true;
  });
  ::kill(supervisor_pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(supervisor_pid, &status, 0), supervisor_pid);
  ASSERT_TRUE(all_ready);
  // Each orphan comes to this process.
  for (const pid_t child : children) {
    pid_t r = 0;
    WaitFor([&] { return (r = ::waitpid(child, &status, WNOHANG)) != 0; });
    ASSERT_EQ(r, child) << "pid " << child << " outlived its supervisor";
    ASSERT_TRUE(WIFSIGNALED(status)) << "pid " << child << ": " << DescribeStatus(status);
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
  }
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  fs::remove_all(ready_dir);
}

TEST(Supervisor, DescribesAStatusAsTheLogsShowIt) {
  EXPECT_EQ(DescribeStatus(SIGKILL), "signal 9");  // a raw status: killed by signal 9
  EXPECT_EQ(DescribeStatus(3 << 8), "exit status 3");
}

}  // namespace
}  // namespace wingman::launch
