// `wingman plan` end to end: JSON keys, exit statuses, SVG, malformed maps.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

namespace {

struct Result {
  int status = -1;
  std::string out;
};

Result RunPlan(const std::string& args) {
  const std::string cmd = std::string(WINGMAN_BINARY) + " plan " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

const std::string kMaps = WINGMAN_TEST_MAPS;

TEST(CmdPlan, JsonOnTheDefaultMap) {
  const Result r = RunPlan("--json --repeat 3");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  for (const char* key : {"status", "cells", "velocity_ms", "arrival_ms", "path_ms", "smooth_ms", "total_ms", "points",
                          "length", "min_clearance", "collision_free", "curvature_raw", "curvature_smoothed"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["status"], "success");
  EXPECT_EQ(j["cells"], 70 * 70 * 20);
  EXPECT_EQ(j["collision_free"], true);
  EXPECT_EQ(j["repeat"], 3);
  EXPECT_LT(j["curvature_smoothed"].get<double>(), j["curvature_raw"].get<double>());
}

TEST(CmdPlan, StartGoalOnAFixtureAndSvg) {
  const auto svg = std::filesystem::temp_directory_path() / "wingman_cmd_plan_test.svg";
  const Result r = RunPlan("--map boxes:" + kMaps + "/walls.yaml --start 3,10,4 --goal 36,10,4 --svg " + svg.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("collision-free"), std::string::npos) << r.out;
  std::ifstream in(svg);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("top view"), std::string::npos);
  EXPECT_NE(text.find("side view"), std::string::npos);
  EXPECT_NE(text.find("polyline"), std::string::npos);
  std::filesystem::remove(svg);
}

TEST(CmdPlan, ScenariosAndNoSmooth) {
  for (const char* place : {"near-start", "middle", "near-goal"}) {
    const Result r = RunPlan(std::string("--json --no-smooth --seed 3 --scenario ") + place);
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
    EXPECT_EQ(j["scenario"], place);
    EXPECT_EQ(j["smooth_ms"], 0.0);
    EXPECT_EQ(j["curvature_raw"], j["curvature_smoothed"]);
  }
}

TEST(CmdPlan, ExitStatuses) {
  const Result bad_map = RunPlan("--map boxes:" + kMaps + "/bad_box.yaml");
  EXPECT_EQ(bad_map.status, 2) << bad_map.out;
  EXPECT_NE(bad_map.out.find("bad_box.yaml: box 1"), std::string::npos) << bad_map.out;
  EXPECT_EQ(RunPlan("--map raw:" + kMaps + "/truncated.raw").status, 2);
  EXPECT_EQ(RunPlan("--start 1,2 --goal 3,4,5").status, 2);
  EXPECT_EQ(RunPlan("--start 1,2,3").status, 2);
  EXPECT_EQ(RunPlan("--scenario sideways").status, 2);
  const Result in_wall = RunPlan("--json --map boxes:" + kMaps + "/walls.yaml --start 10,5,3 --goal 36,10,4");
  EXPECT_EQ(in_wall.status, 1);
  EXPECT_NE(in_wall.out.find("start-in-obstacle"), std::string::npos) << in_wall.out;
}

}  // namespace
