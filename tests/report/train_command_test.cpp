// report/train_command.h: `wingman train` refuses a distributed transport before it makes a run
// folder, and a short in-process run writes the run folder's files.
#include "report/train_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

namespace wingman::report {
namespace {

namespace fs = std::filesystem;

// The small fixture set of the launch tests (seconds to plan), a short DQN budget, no tiers.
AppConfig SmallTrainConfig(const fs::path& runs) {
  AppConfig config = ResolveConfig<AppConfig>(
      "", {"seed=1", "scenarios.mode=library", "scenarios.train_per_place=10",
           "scenarios.held_out=30", "scenarios.held_out_map_per_place=1",
           "scenarios.held_out_maps=['city:seed=1001']", "scenarios.starts_per_setup=5",
           "eval.tiers=[]", "eval.set=held_out", "eval.episodes=10", "eval.set_cache=false",
           "train.algo=dqn", "train.budget=1500", "train.envs=4", "run.dir=" + runs.string(),
           "run.name=t"});
  return config;
}

class TrainCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    runs_ = fs::temp_directory_path() / ("wingman-train-command-" + std::to_string(::getpid()));
    fs::remove_all(runs_);
  }
  void TearDown() override { fs::remove_all(runs_); }
  fs::path runs_;
};

TEST_F(TrainCommandTest, RefusesDdsBeforeMakingARunFolder) {
  try {
    RunTrainCommand({SmallTrainConfig(runs_), "dds"});
    FAIL() << "a dds train ran";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--transport 'dds': `wingman train` runs in one process (inproc); distributed "
              "training over DDS is `wingman launch`");
  }
  EXPECT_FALSE(fs::exists(runs_));
}

TEST_F(TrainCommandTest, AShortRunWritesItsRunFolder) {
  const TrainCommandSummary s = RunTrainCommand({SmallTrainConfig(runs_), "inproc"});
  EXPECT_EQ(s.run_dir, runs_ / "t");
  EXPECT_EQ(s.final_checkpoint, runs_ / "t" / "checkpoints" / "final.wnet");
  for (const char* f : {"config.yaml", "metrics.jsonl", "eval.json", "summary.json",
                        "checkpoints/final.wnet"}) {
    EXPECT_TRUE(fs::is_regular_file(s.run_dir / f)) << f;
  }
  EXPECT_FALSE(fs::exists(s.run_dir / "test_tiers.json"));  // eval.tiers = []
}

}  // namespace
}  // namespace wingman::report
