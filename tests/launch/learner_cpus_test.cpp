// launch.learner_cpus in the learner process: the threads started by the transport run on the
// other CPUs, the calling (training) thread on the last ones.
#include "launch/learner_cpus.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <thread>

namespace wingman::launch {
namespace {

std::vector<int> CallingThreadCpus() {
  return transport::ThreadCpus(::getpid(), static_cast<pid_t>(::syscall(SYS_gettid)));
}

// Runs `body` on a thread of its own, so that the test process's CPU set stays as it was.
template <class F>
void OnOwnThread(F body) {
  std::thread t(body);
  t.join();
}

TEST(LearnerCpus, TheStartedThreadsRunOffTheLastCpusAndTheCallerOnThem) {
  const std::vector<int> all = CallingThreadCpus();
  if (all.size() < 2) GTEST_SKIP() << "one CPU: nothing to split";
  OnOwnThread([&] {
    std::vector<int> started_on;
    const transport::CpuSplit split = StartThreadsOffTrainingCpus(1, [&] {
      std::thread t([&] { started_on = CallingThreadCpus(); });
      t.join();
    });
    ASSERT_FALSE(split.empty());
    EXPECT_EQ(split.last, std::vector<int>{all.back()});
    EXPECT_EQ(started_on, split.rest);
    EXPECT_EQ(CallingThreadCpus(), split.last);
  });
}

TEST(LearnerCpus, WithoutLearnerCpusNothingMoves) {
  const std::vector<int> all = CallingThreadCpus();
  OnOwnThread([&] {
    bool ran = false;
    for (const uint32_t k : {0u, static_cast<uint32_t>(all.size())}) {
      EXPECT_TRUE(StartThreadsOffTrainingCpus(k, [&] { ran = true; }).empty());
      EXPECT_TRUE(ran);
      EXPECT_EQ(CallingThreadCpus(), all);
    }
  });
}

}  // namespace
}  // namespace wingman::launch
