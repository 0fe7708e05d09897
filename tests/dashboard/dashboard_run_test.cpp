// dashboard/dashboard_run.h: the requests `wingman dashboard` refuses, the hub's options from the
// config section, and a run's map drawn from its config.yaml.
#include "dashboard/dashboard_run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace wingman::dashboard {
namespace {

namespace fs = std::filesystem;

class DashboardRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("wingman-dashboard-run-" + std::to_string(std::random_device{}()));
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

// A subscription that is never made: CheckDashboardRun only asks whether there is one.
std::unique_ptr<DashboardSubscriber> NoSubscriber(Hub&, RunRecorder*) { return nullptr; }

TEST_F(DashboardRunTest, RefusesNothingToFollowAndMissingFolders) {
  DashboardRun run;
  EXPECT_EQ(CheckDashboardRun(run),
            "nothing to follow: give --run-dir DIR (a run folder, or a folder of run folders such "
            "as runs/)");
  run.subscribe = NoSubscriber;
  EXPECT_EQ(CheckDashboardRun(run), "");
  run.record_dir = (root_ / "none").string();
  EXPECT_EQ(CheckDashboardRun(run), "--record '" + run.record_dir + "' is not a folder");
  run.record_dir = root_.string();
  EXPECT_EQ(CheckDashboardRun(run), "");
  run.subscribe = nullptr;
  run.run_dirs = {root_.string()};
  EXPECT_EQ(CheckDashboardRun(run), "--record needs the DDS subscriber (drop --no-dds)");
  run.record_dir.clear();
  EXPECT_EQ(CheckDashboardRun(run), "");
  run.run_dirs.push_back((root_ / "gone").string());
  EXPECT_EQ(CheckDashboardRun(run), "--run-dir '" + (root_ / "gone").string() + "' is not a folder");
}

TEST(DashboardRun, ModelOptionsComeFromTheConfigSection) {
  DashboardOptions o;
  o.window = 7;
  o.recent_episodes = 3;
  o.max_points = 500;
  o.episode_point_s = 0.5;
  o.lost_after_s = 9;
  const ModelOptions m = ModelOptionsOf(o);
  EXPECT_EQ(m.window, 7u);
  EXPECT_EQ(m.recent_episodes, 3u);
  EXPECT_EQ(m.max_points, 500u);
  EXPECT_EQ(m.episode_point_period_s, 0.5);
  EXPECT_EQ(m.lost_after_s, 9);
}

TEST_F(DashboardRunTest, DrawsTheMapOfTheRunsConfig) {
  EXPECT_FALSE(LoadRunWorld(root_).has_value());  // no config.yaml
  std::ofstream(root_ / "config.yaml") << "map:\n  spec: city:seed=4,nx=24,ny=20,nz=8\n";
  const std::optional<World> world = LoadRunWorld(root_);
  ASSERT_TRUE(world.has_value());
  EXPECT_EQ(world->nx, 24);
  EXPECT_EQ(world->ny, 20);
  EXPECT_EQ(world->nz, 8);
  EXPECT_FALSE(world->buildings.empty());
  // The full z = 0 layer is the ground: buildings stand on it (cell 1 starts at z = 0.5).
  for (const WorldBox& b : world->buildings) EXPECT_DOUBLE_EQ(b.z0, 0.5);
}

}  // namespace
}  // namespace wingman::dashboard
