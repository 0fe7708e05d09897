// planner/plan_command.h: the repeated, timed plan of `wingman plan`, its JSON and SVG.
#include "planner/plan_command.h"

#include <gtest/gtest.h>

#include "planner/maps.h"

namespace wingman::planner {
namespace {

const std::string kMaps = WINGMAN_TEST_MAPS;

PlanCommandOptions WallsOptions() {
  PlanCommandOptions o;
  o.map = std::make_shared<const VoxelMap>(LoadMap("boxes:" + kMaps + "/walls.yaml"));
  o.map_spec = "boxes:walls";
  o.start = {3, 10, 4};
  o.goal = {36, 10, 4};
  return o;
}

TEST(PlanCommand, PlansSmoothsAndChecksThePath) {
  PlanCommandOptions o = WallsOptions();
  o.repeat = 2;
  const PlanCommandSummary s = RunPlanCommand(o);
  ASSERT_TRUE(s.ok) << s.plan.summary.message;
  EXPECT_EQ(s.repeats, 2u);
  EXPECT_TRUE(s.collision_free);
  EXPECT_GT(s.length, 30.0);
  const nlohmann::json j = PlanCommandJson(o, s);
  EXPECT_EQ(j["status"], "success");
  EXPECT_EQ(j["map"], "boxes:walls");
  EXPECT_EQ(j["repeat"], 2);
  EXPECT_EQ(j["points"], s.final_path.size());
  EXPECT_FALSE(j.contains("scenario"));
  const std::string svg = PlanCommandSvg(o, s);
  EXPECT_NE(svg.find("start (3.0, 10.0, 4.0)"), std::string::npos);
  EXPECT_NE(svg.find("slave smoothed (Ceres)"), std::string::npos);
}

TEST(PlanCommand, AFailedPlanStopsTheRepeats) {
  PlanCommandOptions o = WallsOptions();
  o.start = {-5, 10, 4};  // outside the map
  o.repeat = 3;
  const PlanCommandSummary s = RunPlanCommand(o);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.repeats, 1u);
  EXPECT_FALSE(s.collision_free);
  EXPECT_EQ(PlanCommandJson(o, s)["smoothing"], "none");
}

TEST(PlanCommand, ParsesAndFormatsPoints) {
  Eigen::Vector3d p;
  ASSERT_TRUE(ParsePoint("1.5,-2,3", &p));
  EXPECT_EQ(FormatPoint(p), "(1.5, -2.0, 3.0)");
  EXPECT_FALSE(ParsePoint("1,2", &p));
  EXPECT_FALSE(ParsePoint("1,2,3,4", &p));
  EXPECT_FALSE(ParsePoint("1,,3", &p));
  EXPECT_FALSE(ParsePoint("1,2,nan", &p));
}

}  // namespace
}  // namespace wingman::planner
