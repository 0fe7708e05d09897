#include "transport/process.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

namespace wingman::transport {
namespace {

using namespace std::chrono_literals;

// A process whose parent (named in $WINGMAN_PARENT_PID) is not its parent any more was
// re-parented: the launcher is gone, and the watch stops it at once.
TEST(ParentWatch, StopsAProcessWhoseParentIsGone) {
  const pid_t not_my_parent = ::getppid() + 1;
  ::setenv(kParentPidVariable, std::to_string(not_my_parent).c_str(), 1);
  std::atomic<bool> stop{false};
  {
    const ParentWatch watch(stop, 60, /*any_stop=*/false, "test");
    EXPECT_TRUE(stop.load());
    EXPECT_TRUE(watch.parent_gone());
  }
  ::setenv(kParentPidVariable, std::to_string(::getppid()).c_str(), 1);
  stop = false;
  {
    const ParentWatch watch(stop, 60, /*any_stop=*/false, "test");
    std::this_thread::sleep_for(300ms);  // one look at the parent at least
    EXPECT_FALSE(stop.load());
    EXPECT_FALSE(watch.parent_gone());
  }
  ::unsetenv(kParentPidVariable);
}

TEST(ParentWatchDeathTest, EndsAProcessWhoseStopTakesLongerThanTheGrace) {
  ::unsetenv(kParentPidVariable);
  EXPECT_EXIT(
      {
        std::atomic<bool> stop{false};
        const ParentWatch watch(stop, 0.3, /*any_stop=*/true, "test");
        stop = true;
        std::this_thread::sleep_for(30s);  // a teardown that hangs
      },
      ::testing::ExitedWithCode(kOrphanExitStatus), "still running");
}

// The child of SpawnProcess gets the parent-death signal and $WINGMAN_PARENT_PID, and the
// environment entries asked for.
TEST(SpawnProcess, HandsTheChildItsParentAndItsEnvironment) {
  const std::string out =
      ::testing::TempDir() + "/spawn-env-" + std::to_string(::getpid()) + ".txt";
  std::remove(out.c_str());  // SpawnProcess appends
  const pid_t pid =
      SpawnProcess({"/bin/sh", "-c", "echo $WINGMAN_PARENT_PID $WINGMAN_TEST_ENTRY"}, out,
                   SpawnOptions{.parent_death_signal = SIGTERM, .env = {"WINGMAN_TEST_ENTRY=42"}});
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::ifstream in(out);
  std::string parent, entry;
  in >> parent >> entry;
  EXPECT_EQ(parent, std::to_string(::getpid()));
  EXPECT_EQ(entry, "42");
  std::remove(out.c_str());
}

// A child that holds `lock` (flock, as a Fast DDS participant holds its segment's _el file)
// until it is killed.
pid_t HoldLock(const std::string& lock) {
  int ready[2];
  EXPECT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // As after an exec: none of the parent's close-on-exec descriptors (the janitor's held locks).
    for (int fd = 3; fd < 1024; ++fd) {
      if (fd != ready[1] && (::fcntl(fd, F_GETFD) & FD_CLOEXEC)) ::close(fd);
    }
    const int fd = ::open(lock.c_str(), O_RDONLY);
    if (fd < 0 || ::flock(fd, LOCK_EX) != 0) ::_exit(1);
    char c = 1;
    if (::write(ready[1], &c, 1) != 1) ::_exit(1);
    for (;;) ::pause();
  }
  char c = 0;
  EXPECT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  ::close(ready[1]);
  return pid;
}

void Touch(const std::filesystem::path& file) { std::ofstream(file) << "x"; }

// The janitor removes, at the end, what its dead children created, and never a file it did not
// see a child hold, nor one held again.
TEST(DdsShmJanitor, RemovesItsDeadChildrensFilesAtTheEndAndNothingElse) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::canonical(fs::temp_directory_path()) / ("wingman-shm-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string seg = "fastrtps_0123456789abcdef", port = "fastrtps_port40910",
                    stranger = "fastrtps_fedcba9876543210", again = "fastrtps_port40912";
  for (const auto& n : {seg, port, stranger, again}) {
    Touch(dir / n);
    Touch(dir / (n + "_el"));
  }
  Touch(dir / ("sem." + port + "_mutex"));
  DdsShmJanitor janitor(dir.string());
  const pid_t child = HoldLock((dir / (seg + "_el")).string());
  const pid_t child_port = HoldLock((dir / (port + "_el")).string());
  const pid_t child_again = HoldLock((dir / (again + "_el")).string());
  janitor.Observe(child);
  janitor.Observe(child);  // seen again: recorded once
  janitor.Observe(child_port);
  janitor.Observe(child_again);
  EXPECT_EQ(janitor.owned(child), 1u);
  EXPECT_EQ(janitor.owned(child_port), 1u);
  for (pid_t p : {child, child_port, child_again}) {
    ::kill(p, SIGKILL);
    ::waitpid(p, nullptr, 0);
    janitor.Died(p);
  }
  EXPECT_EQ(janitor.pending(), 3u);
  EXPECT_TRUE(fs::exists(dir / seg));  // nothing goes before Sweep
  const pid_t successor = HoldLock((dir / (again + "_el")).string());  // the name is in use again
  EXPECT_EQ(janitor.Sweep(), 2);
  EXPECT_EQ(janitor.pending(), 0u);
  EXPECT_FALSE(fs::exists(dir / seg));
  EXPECT_FALSE(fs::exists(dir / (seg + "_el")));
  EXPECT_FALSE(fs::exists(dir / port));
  EXPECT_FALSE(fs::exists(dir / ("sem." + port + "_mutex")));
  EXPECT_TRUE(fs::exists(dir / stranger));  // never held by a child: not ours
  EXPECT_TRUE(fs::exists(dir / again));     // held again
  ::kill(successor, SIGKILL);
  ::waitpid(successor, nullptr, 0);
  EXPECT_EQ(janitor.Sweep(), 0);  // forgotten once swept
  fs::remove_all(dir);
}

// Whether a Fast DDS peer would see the lock's owner alive (RobustExclusiveLock::is_locked).
bool Locked(const std::string& lock) {
  const int fd = ::open(lock.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!locked) ::flock(fd, LOCK_UN);
  ::close(fd);
  return locked;
}

// The held locks are bounded by the descriptor limit, so the janitor lifts the soft limit to the
// hard one.
TEST(DdsShmJanitor, RaisesTheSoftDescriptorLimitToTheHardLimit) {
  struct rlimit before {};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &before), 0);
  struct rlimit low = before;
  low.rlim_cur = std::min<rlim_t>(before.rlim_max, 256);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  { DdsShmJanitor janitor(::testing::TempDir()); }
  struct rlimit after {};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &after), 0);
  EXPECT_EQ(after.rlim_cur, before.rlim_max);
  ::setrlimit(RLIMIT_NOFILE, &before);
}

// Every Fast DDS participant with a peer's segment mapped removes it once the peer's lock is free,
// and a listener left with a descriptor into a removed segment hears nothing more (Fast DDS
// 2.9.1). So the lock of a dead child's segment stays held until the sweep; no port's is.
TEST(DdsShmJanitor, KeepsADeadChildsSegmentLockedUntilTheSweep) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::canonical(fs::temp_directory_path()) / ("wingman-shm-held-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string seg = "fastrtps_00112233445566ff", port = "fastrtps_port40920";
  for (const auto& n : {seg, port}) {
    Touch(dir / n);
    Touch(dir / (n + "_el"));
  }
  const std::string seg_lock = (dir / (seg + "_el")).string(), port_lock = (dir / (port + "_el")).string();
  DdsShmJanitor janitor(dir.string());
  const pid_t child = HoldLock(seg_lock);
  const pid_t child_port = HoldLock(port_lock);
  janitor.Observe(child);
  janitor.Observe(child_port);
  janitor.Observe(child);
  EXPECT_EQ(janitor.held(), 1u);
  EXPECT_EQ(janitor.hold_failures(), 0u);
  for (pid_t p : {child, child_port}) {
    ::kill(p, SIGKILL);
    ::waitpid(p, nullptr, 0);
    janitor.Died(p);
  }
  EXPECT_TRUE(Locked(seg_lock));    // the peers see the segment's owner alive and keep it
  EXPECT_FALSE(Locked(port_lock));  // a dead listener's port is free, for Fast DDS to recreate
  EXPECT_EQ(janitor.Sweep(), 2);
  EXPECT_EQ(janitor.held(), 0u);
  EXPECT_FALSE(fs::exists(dir / seg));
  EXPECT_FALSE(fs::exists(seg_lock));
  EXPECT_FALSE(fs::exists(dir / port));
  fs::remove_all(dir);
}

TEST(FindSiblingProgram, LooksBesideTheRunningExecutable) {
  std::string path;
  const std::filesystem::path self = SelfExecutable();
  EXPECT_TRUE(FindSiblingProgram(self.filename().string(), &path));
  EXPECT_EQ(path, self.string());
  EXPECT_FALSE(FindSiblingProgram("no-such-program", &path));
  EXPECT_EQ(path, (self.parent_path() / "no-such-program").string());
}

bool StopSignalsBlocked() {
  sigset_t mask;
  ::sigprocmask(SIG_BLOCK, nullptr, &mask);
  return sigismember(&mask, SIGINT) == 1 || sigismember(&mask, SIGTERM) == 1;
}

TEST(ExecUnlessStopped, AStopEndsItBeforeTheExecAndAFailedExecReturns) {
  std::atomic<bool> stop{true};
  bool called = false;
  EXPECT_EQ(ExecUnlessStopped("/bin/true", {"true"}, stop, [&] { called = true; }), ExecOutcome::kStopped);
  EXPECT_FALSE(called);
  EXPECT_FALSE(StopSignalsBlocked());
  stop = false;
  EXPECT_EQ(ExecUnlessStopped("/nonexistent/program", {"program"}, stop, [&] { called = true; }),
            ExecOutcome::kFailed);
  EXPECT_EQ(errno, ENOENT);
  EXPECT_TRUE(called);
  EXPECT_FALSE(StopSignalsBlocked());
}

}  // namespace
}  // namespace wingman::transport
