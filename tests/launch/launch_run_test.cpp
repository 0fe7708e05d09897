// launch/launch_run.h: where a launch's run folder is, and a launch refused before anything
// is started.
#include "launch/launch_run.h"

#include <gtest/gtest.h>

#include <atomic>

namespace wingman::launch {
namespace {

TEST(LaunchRun, RunFolderIsTheResumedOneOrNamedUnderRunDir) {
  AppConfig config;
  config.run.dir = "some/runs";
  config.run.name = "mine";
  EXPECT_EQ(LaunchRunDir(config, ""), std::filesystem::path("some/runs/mine"));
  EXPECT_EQ(LaunchRunDir(config, "old/runs/r7"), std::filesystem::path("old/runs/r7"));
  config.run.name.clear();
  const std::filesystem::path fresh = LaunchRunDir(config, "");
  EXPECT_EQ(fresh.parent_path(), std::filesystem::path("some/runs"));
  EXPECT_EQ(fresh.filename().string().rfind("launch-", 0), 0u) << fresh;
}

TEST(LaunchRun, RefusesAnInProcessTransportBeforeMakingTheRunFolder) {
  const std::atomic<bool> stop{false};
  LaunchRequest r;
  r.config.transport.kind = "inproc";
  r.config.run.dir = testing::TempDir() + "/launch-run-test";
  r.config.run.name = "never";
  r.stop = &stop;
  try {
    RunLaunch(r);
    FAIL() << "an inproc launch ran";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "transport.kind = 'inproc': `wingman launch` runs separate processes over DDS; in one "
              "process use `wingman train --transport inproc`");
  }
  EXPECT_FALSE(std::filesystem::exists(r.config.run.dir + "/never"));
}

}  // namespace
}  // namespace wingman::launch
