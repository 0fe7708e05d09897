// For the tests that start `wingman launch` (or another child process): a guard that, when the
// test leaves its scope before the child was waited for (a failed ASSERT), stops the child so
// that no launcher, learner or worker outlives the test and loads the machine under the next
// one. SIGINT first (the launcher stops its children cleanly), SIGKILL after `grace`; the
// launcher's children get SIGTERM when it dies (PR_SET_PDEATHSIG, launch/run_children.h).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

namespace wingman::transport::testing {

class KillOnExit {
 public:
  explicit KillOnExit(const pid_t& pid, std::chrono::seconds grace = std::chrono::seconds(60))
      : pid_(pid), grace_(grace) {}
  KillOnExit(const KillOnExit&) = delete;
  KillOnExit& operator=(const KillOnExit&) = delete;

  // `pid` is read here, not when the guard was made (a test may restart the child into the same
  // variable). A child already waited for is left alone: waitpid says ECHILD.
  ~KillOnExit() {
    if (pid_ <= 0) return;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != 0) return;  // reaped now, or not our child any more
    std::fprintf(stderr, "KillOnExit: child %d still running at the end of the test: SIGINT\n",
                 static_cast<int>(pid_));
    ::kill(pid_, SIGINT);
    const auto deadline = std::chrono::steady_clock::now() + grace_;
    while (std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(pid_, &status, WNOHANG) != 0) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::fprintf(stderr, "KillOnExit: child %d did not stop: SIGKILL\n", static_cast<int>(pid_));
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
  }

 private:
  const pid_t& pid_;
  std::chrono::seconds grace_;
};

}  // namespace wingman::transport::testing
