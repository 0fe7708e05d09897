// The wingman children's command lines, environments and scheduling, as the supervisor starts
// them (nothing is started here), and the small run-folder helpers of the launcher.
#include "launch/run_children.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <regex>
#include <set>

namespace wingman::launch {
namespace {

namespace fs = std::filesystem;

RunChildrenOptions TestOptions() {
  RunChildrenOptions o;
  o.executable = "/opt/wingman";
  o.run_dir = "/runs/r";
  o.config_file = "/runs/r/config.yaml";
  o.run_id = "r-0000002a";
  o.domain_id = 232;
  o.run_key_entry = "WINGMAN_RUN_KEY=00ff";
  o.cpus = {0, 1};
  return o;
}

// The value after `flag` in `argv`, or "" if absent.
std::string ValueOf(const std::vector<std::string>& argv, const std::string& flag) {
  const auto it = std::find(argv.begin(), argv.end(), flag);
  return it == argv.end() || it + 1 == argv.end() ? "" : *(it + 1);
}

// The participant id from `--set transport.participant_id=P`; -1 if absent.
int ParticipantIdOf(const std::vector<std::string>& argv) {
  for (const auto& a : argv) {
    if (a.rfind("transport.participant_id=", 0) == 0) return std::stoi(a.substr(25));
  }
  return -1;
}

TEST(RunChildren, AWorkerRunsWingmanWorkerWithItsIdAndTheRunKey) {
  RunChildrenOptions o = TestOptions();
  o.role_profiles = {{"learner", "/runs/r/security/learner.xml"},
                     {"worker", "/runs/r/security/worker.xml"}};
  const ChildSpec w = MakeRunChildren(o).worker(2);
  ASSERT_GE(w.argv.size(), 8u);
  EXPECT_EQ(std::vector<std::string>(w.argv.begin(), w.argv.begin() + 8),
            (std::vector<std::string>{"/opt/wingman", "worker", "--id", "2", "--run-id",
                                      "r-0000002a", "--config", "/runs/r/config.yaml"}));
  EXPECT_EQ(
      std::count(w.argv.begin(), w.argv.end(), "transport.qos_file=/runs/r/security/worker.xml"),
      1);
  EXPECT_GE(ParticipantIdOf(w.argv), 0);
  EXPECT_EQ(w.log_file, "/runs/r/logs/worker-2.log");
  EXPECT_EQ(w.spawn.parent_death_signal, SIGTERM);
  EXPECT_EQ(w.spawn.env, std::vector<std::string>{"WINGMAN_RUN_KEY=00ff"});
  EXPECT_EQ(w.spawn.cpus, (std::vector<int>{0, 1}));
  EXPECT_FALSE(w.spawn.own_session);  // launch.worker_nice = 0
  EXPECT_EQ(w.spawn.nice, 0);
}

TEST(RunChildren, NiceWorkersRunInASessionOfTheirOwn) {
  RunChildrenOptions o = TestOptions();
  o.launch.worker_nice = 19;
  const ChildSpec w = MakeRunChildren(o).worker(0);
  EXPECT_TRUE(w.spawn.own_session);
  EXPECT_EQ(w.spawn.nice, 19);
}

TEST(RunChildren, TheLearnerResumesWhenAskedAndRunsOnEveryCpu) {
  RunChildrenOptions o = TestOptions();
  o.launch.learner_own_session = true;
  const ChildFactory children = MakeRunChildren(o);
  const ChildSpec first = children.learner(false), resumed = children.learner(true);
  EXPECT_EQ(first.argv[1], "learner");
  EXPECT_EQ(ValueOf(first.argv, "--run-dir"), "/runs/r");
  EXPECT_EQ(ValueOf(first.argv, "--resume"), "");
  EXPECT_EQ(ValueOf(resumed.argv, "--resume"), "/runs/r");
  EXPECT_EQ(ValueOf(resumed.argv, "--linger-s"), "120");
  EXPECT_EQ(first.log_file, "/runs/r/logs/learner.log");
  EXPECT_TRUE(first.spawn.own_session);
  EXPECT_EQ(first.spawn.parent_death_signal, SIGTERM);
  EXPECT_EQ(first.spawn.env, std::vector<std::string>{"WINGMAN_RUN_KEY=00ff"});
  EXPECT_TRUE(first.spawn.cpus.empty());
  EXPECT_EQ(std::count(first.argv.begin(), first.argv.end(), "--set"), 1);  // no profile
}

TEST(RunChildren, TheDashboardOnlyWhenAskedForWithoutTheRunKey) {
  RunChildrenOptions o = TestOptions();
  o.dashboard = false;
  EXPECT_FALSE(MakeRunChildren(o).dashboard);
  o.dashboard = true;
  o.run_dir = fs::path(::testing::TempDir()) / ("run-children-" + std::to_string(::getpid()));
  fs::create_directories(o.run_dir);
  std::ofstream(o.run_dir / "dashboard.url") << "http://old\n";
  const ChildSpec d = MakeRunChildren(o).dashboard();
  EXPECT_FALSE(fs::exists(o.run_dir / "dashboard.url"));  // an earlier dashboard's URL is gone
  EXPECT_EQ(d.argv[1], "dashboard");
  EXPECT_EQ(ValueOf(d.argv, "--url-file"), (o.run_dir / "dashboard.url").string());
  EXPECT_EQ(ValueOf(d.argv, "--record"), o.run_dir.string());
  EXPECT_TRUE(d.spawn.env.empty());
  EXPECT_EQ(d.spawn.cpus, (std::vector<int>{0, 1}));
  fs::remove_all(o.run_dir);
}

TEST(RunChildren, EveryStartGetsAParticipantIdOfItsOwn) {
  const ChildFactory children = MakeRunChildren(TestOptions());
  std::set<int> ids;
  for (int round = 0; round < 3; ++round) {
    ids.insert(ParticipantIdOf(children.learner(round > 0).argv));
    for (uint32_t w = 0; w < 4; ++w) ids.insert(ParticipantIdOf(children.worker(w).argv));
  }
  EXPECT_EQ(ids.size(), 15u);
  EXPECT_EQ(ids.count(-1), 0u);
}

TEST(RunChildren, SupervisorOptionsComeFromTheLaunchSection) {
  LaunchOptions launch;
  launch.workers = 7;
  launch.restart_workers = false;
  launch.max_restarts = 9;
  launch.restart_delay_s = 1.5;
  launch.restart_learner = false;
  const SupervisorOptions o = SupervisorOptionsOf(launch, /*resume=*/true);
  EXPECT_EQ(o.workers, 7u);
  EXPECT_TRUE(o.resume);
  EXPECT_FALSE(o.restart_workers);
  EXPECT_EQ(o.max_restarts, 9u);
  EXPECT_EQ(o.restart_delay_s, 1.5);
  EXPECT_FALSE(o.restart_learner);
  EXPECT_TRUE(o.IsValid(nullptr));
}

TEST(RunChildren, RunIdsAreTheNameAndEightHexDigits) {
  EXPECT_TRUE(std::regex_match(NewRunId("launch-x"), std::regex("launch-x-[0-9a-f]{8}")));
  EXPECT_TRUE(std::regex_match(NewRunKeyEntry(), std::regex("WINGMAN_RUN_KEY=[0-9a-f]+")));
}

TEST(RunChildren, AResumedRunKeepsItsRunIdAndANewRunGetsOne) {
  const fs::path run =
      fs::path(::testing::TempDir()) / ("run-id-" + std::to_string(::getpid())) / "my-run";
  fs::remove_all(run.parent_path());
  fs::create_directories(run);
  const std::string first = ResolveRunId(run, /*resume=*/true);  // no run_id yet: a new one
  EXPECT_TRUE(std::regex_match(first, std::regex("my-run-[0-9a-f]{8}"))) << first;
  std::string written;
  std::getline(std::ifstream(run / "run_id"), written);
  EXPECT_EQ(written, first);
  EXPECT_EQ(ResolveRunId(run, /*resume=*/true), first);
  EXPECT_NE(ResolveRunId(run, /*resume=*/false), first);  // 32 random bits
  fs::remove_all(run.parent_path());
}

TEST(RunChildren, TheLearnerHasFinishedOnlyWithAResultWrittenSinceTheLaunch) {
  const fs::path file =
      fs::path(::testing::TempDir()) / ("learner-json-" + std::to_string(::getpid()));
  std::ofstream(file) << "{}\n";
  fs::last_write_time(file, fs::file_time_type::clock::now() - std::chrono::hours(1));
  const auto finished = LearnerFinished(file);
  EXPECT_FALSE(finished());  // an earlier launch's result
  fs::last_write_time(file, fs::file_time_type::clock::now() + std::chrono::seconds(1));
  EXPECT_TRUE(finished());
  fs::remove(file);
  EXPECT_FALSE(finished());

  nlohmann::json result;
  std::string why;
  EXPECT_FALSE(ReadLearnerResult(file, &result, &why));
  EXPECT_FALSE(why.empty());
  std::ofstream(file) << R"({"env_steps": 5})";
  ASSERT_TRUE(ReadLearnerResult(file, &result, &why));
  EXPECT_EQ(result["env_steps"], 5);
  fs::remove(file);
}

TEST(RunChildren, TheDashboardUrlIsTheFirstLineOfItsFile) {
  const fs::path file = fs::path(::testing::TempDir()) / ("url-" + std::to_string(::getpid()));
  fs::remove(file);
  EXPECT_EQ(ReadDashboardUrl(file), "");
  std::ofstream(file) << "";
  EXPECT_EQ(ReadDashboardUrl(file), "");
  std::ofstream(file) << "http://127.0.0.1:8080/\n";
  EXPECT_EQ(ReadDashboardUrl(file), "http://127.0.0.1:8080/");
  fs::remove(file);
}

}  // namespace
}  // namespace wingman::launch
