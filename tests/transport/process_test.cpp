#include "transport/process.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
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

}  // namespace
}  // namespace wingman::transport
