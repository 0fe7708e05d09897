// report/eval_command.h: the evaluation set picked from --scenarios and bare --set names, the
// run folder's config found from the checkpoint, and the requests refused before anything flies.
#include "report/eval_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

namespace wingman::report {
namespace {

namespace fs = std::filesystem;

class EvalCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("wingman-eval-command-" + std::to_string(::getpid()));
    fs::create_directories(root_ / "run" / "checkpoints");
    checkpoint_ = (root_ / "run" / "checkpoints" / "x.wnet").string();
    loose_ = (root_ / "loose.wnet").string();
    std::ofstream(checkpoint_) << "not a network";
    std::ofstream(loose_) << "not a network";
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
  std::string checkpoint_, loose_;
};

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST_F(EvalCommandTest, BareSetNamesAreTheSetAndTheRestStayOverrides) {
  const EvalSelection s = SelectEval(loose_, "", "", {"eval.episodes=5", "near-goal", "seed=2"});
  EXPECT_EQ(s.set, "near-goal");
  EXPECT_EQ(s.overrides, (std::vector<std::string>{"eval.episodes=5", "seed=2"}));
  EXPECT_EQ(s.config_file, "");
  EXPECT_EQ(SelectEval(loose_, "middle", "", {"middle"}).set, "middle");
  EXPECT_EQ(SelectEval(loose_, "held-out", "", {}).set, "held-out");
}

TEST_F(EvalCommandTest, BadSetsAndMissingCheckpointsAreRefused) {
  EXPECT_EQ(ErrorOf([&] { SelectEval(root_ / "none.wnet", "", "", {}); }),
            "--checkpoint '" + (root_ / "none.wnet").string() + "': no such file");
  EXPECT_EQ(ErrorOf([&] { SelectEval(loose_, "", "", {"bogus"}); }),
            "--set 'bogus': neither a config override key=value nor an evaluation set (validation, "
            "held-out, unseen-maps, near-start, middle, near-goal)");
  EXPECT_EQ(ErrorOf([&] { SelectEval(loose_, "validation", "", {"held-out"}); }),
            "--set 'held-out' and --scenarios 'validation' name two evaluation sets");
  EXPECT_EQ(ErrorOf([&] { SelectEval(loose_, "nope", "", {}); }),
            "--scenarios 'nope': use one of validation, held-out, unseen-maps, near-start, middle, "
            "near-goal");
}

TEST_F(EvalCommandTest, ACheckpointInARunFolderTakesThatRunsConfig) {
  EXPECT_EQ(SelectEval(checkpoint_, "", "", {}).config_file, "");  // no config.yaml yet
  std::ofstream(root_ / "run" / "config.yaml") << "seed: 3\n";
  EXPECT_EQ(SelectEval(checkpoint_, "", "", {}).config_file, (root_ / "run" / "config.yaml").string());
  EXPECT_EQ(SelectEval(checkpoint_, "", "mine.yaml", {}).config_file, "mine.yaml");
}

TEST(EvalCommand, DefaultSetFollowsEvalSet) {
  AppConfig config;
  config.eval.set = "validation";
  EXPECT_EQ(DefaultEvalSet(config), "validation");
  config.eval.set = "held_out_maps";
  EXPECT_EQ(DefaultEvalSet(config), "unseen-maps");
  config.eval.set = "held_out";
  EXPECT_EQ(DefaultEvalSet(config), "held-out");
  config.eval.set = "train";
  EXPECT_NE(ErrorOf([&] { DefaultEvalSet(config); }).find("eval.set = 'train'"), std::string::npos);
}

TEST_F(EvalCommandTest, RequestsThatNameTwoEvaluationsAreRefusedBeforeFlying) {
  EvalCommandRequest r;
  r.checkpoint = loose_;
  r.tier = "T4";
  r.set = "held-out";
  EXPECT_EQ(ErrorOf([&] { RunEvalCommand(r); }), "--tier and --scenarios name two evaluations: give one");
  r.tier.clear();
  r.maps = {"city:seed=3"};
  EXPECT_EQ(ErrorOf([&] { RunEvalCommand(r); }),
            "--map adds a map to tier T4: use it with --tier T4 or --tier all");
  r.maps.clear();
  r.set.clear();
  r.config.eval.set = "train";
  EXPECT_NE(ErrorOf([&] { RunEvalCommand(r); }).find("eval.set = 'train'"), std::string::npos);
}

}  // namespace
}  // namespace wingman::report
