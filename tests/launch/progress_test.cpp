// The progress line read from metrics.jsonl, and summary.json, against hand-written records.
#include "launch/progress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "launch/run_summary.h"

namespace wingman::launch {
namespace {

namespace fs = std::filesystem;

const char* kLearnerRecord =
    R"({"type": "learner", "env_steps": 123456, "env_steps_per_s": 2345.6, "updates": 7890,)"
    R"( "updates_per_s": 150.4, "episodes": 321, "train_success_rate": 0.456,)"
    R"( "inbox": {"workers_alive": 2, "lost_batches": 1}})";

TEST(Progress, TheNewestLearnerAndEvaluationRecordsAPartLineSkipped) {
  const fs::path file =
      fs::path(::testing::TempDir()) / ("progress-" + std::to_string(::getpid()) + ".jsonl");
  {
    std::ofstream out(file);
    out << R"({"type": "learner", "env_steps": 1})"
        << "\n"
        << R"({"type": "eval", "eval": {"success_rate": 0.5}})"
        << "\n\n"
        << R"({"type": "episode", "outcome": "goal"})"
        << "\n"
        << R"({"type": "learner", "env_steps": 2})"
        << "\n"
        << R"({"type": "learner", "env_ste)";  // being written
  }
  Progress p;
  ReadProgress(file, &p);
  EXPECT_EQ(p.learner["env_steps"], 2);
  EXPECT_EQ(p.eval["eval"]["success_rate"], 0.5);
  fs::remove(file);
  ReadProgress(file, &p);  // gone: what was read stays
  EXPECT_EQ(p.learner["env_steps"], 2);
}

TEST(Progress, FormatsTheLineAsTheLauncherPrintsIt) {
  Progress p;
  EXPECT_EQ(FormatProgress(p, 3.4, 2, 0), "\r[    3 s] starting learner and 2 workers...");
  p.learner = nlohmann::json::parse(kLearnerRecord);
  EXPECT_EQ(FormatProgress(p, 61.6, 3, 4),
            "\r[   62 s] env steps    123456 (   2346/s)  updates     7890 (  150/s)  episodes "
            "    321  train success 0.46  eval   -    workers alive 2/3  restarts 4  lost 1   ");
  p.eval = nlohmann::json::parse(R"({"type": "eval", "eval": {"success_rate": 0.9126}})");
  EXPECT_NE(FormatProgress(p, 61.6, 3, 4).find("  eval 0.913  "), std::string::npos);
  p.learner["inbox"]["workers_stalled"] = 1;
  EXPECT_NE(FormatProgress(p, 61.6, 3, 4).find("workers alive 2/3 (1 stalled)  restarts 4"),
            std::string::npos);
}

nlohmann::json LearnerResult() {
  return nlohmann::json::parse(R"({"env_steps": 1000, "updates": 50, "episodes": 7,
      "wall_s": 12.5, "stop_reason": "budget", "time_to_success_s": null,
      "final_eval": {"success_rate": 0.75},
      "transport": {"lost_batches": 1, "rejected": 2, "foreign_run": 3, "impersonation": 4,
                    "times_stalled": 7}})");
}

TEST(RunSummary, TheLearnersResultWithWhatTheLauncherSaw) {
  Summary supervised;
  supervised.worker_restarts = 5;
  supervised.stall_restarts = 2;
  supervised.learner_restarts = 1;
  supervised.shm_cleaned = 6;
  const nlohmann::json s =
      MakeRunSummary({"ddqn", 3, 16, 20.0, false, true, "r-1"}, supervised, LearnerResult());
  EXPECT_EQ(s["algo"], "ddqn");
  EXPECT_EQ(s["workers"], 3);
  EXPECT_EQ(s["envs_per_worker"], 16);
  EXPECT_EQ(s["env_steps"], 1000);
  EXPECT_EQ(s["wall_s"], 20.0);
  EXPECT_EQ(s["learner_wall_s"], 12.5);
  EXPECT_EQ(s["stop_reason"], "budget");
  EXPECT_TRUE(s["time_to_success_s"].is_null());
  EXPECT_EQ(s["final_eval"]["success_rate"], 0.75);
  EXPECT_EQ(s["worker_restarts"], 5);
  EXPECT_EQ(s["stall_restarts"], 2);
  EXPECT_EQ(s["times_stalled"], 7);
  EXPECT_EQ(s["learner_restarts"], 1);
  EXPECT_EQ(s["secure"], true);
  EXPECT_EQ(s["lost_batches"], 1);
  EXPECT_EQ(s["rejected"], 2);
  EXPECT_EQ(s["foreign_run"], 3);
  EXPECT_EQ(s["impersonation"], 4);
  EXPECT_EQ(s["shm_cleaned"], 6);
  EXPECT_EQ(s["run_id"], "r-1");
  EXPECT_EQ(s.size(), 22u);
}

TEST(RunSummary, AStopBySignalIsTheStopReason) {
  const nlohmann::json s = MakeRunSummary(
      {"ppo", 2, 8, 1.0, /*stopped_by_signal=*/true, false, "r-2"}, Summary{}, LearnerResult());
  EXPECT_EQ(s["stop_reason"], "signal");
}

}  // namespace
}  // namespace wingman::launch
