// `wingman play` end to end: the baselines on the held-out starts (straight collides in most
// conflicts, the avoider reaches the goal in most), the SVG of the first episode, bad input.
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

Result RunPlay(const std::string& args) {
  // A small held-out set keeps planning short; held-out maps are not needed here.
  const std::string cmd = std::string(WINGMAN_BINARY) +
                          " play --set scenarios.mode=library --set scenarios.train_per_place=6 --set scenarios.starts_per_setup=3 --set scenarios.held_out=60 "
                          "--set scenarios.held_out_maps=[] " + args + " 2>&1";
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

nlohmann::json Json(const Result& r) { return nlohmann::json::parse(r.out.substr(r.out.rfind('{'))); }

TEST(CmdPlay, StraightCollidesAndTheAvoiderReachesTheGoal) {
  const Result straight = RunPlay("--policy straight --episodes 60 --json");
  const Result avoider = RunPlay("--policy avoider --episodes 60 --json");
  ASSERT_EQ(straight.status, 0) << straight.out;
  ASSERT_EQ(avoider.status, 0) << avoider.out;
  const auto s = Json(straight), a = Json(avoider);
  int total = 0;
  for (const char* k : {"goal", "collision_building", "collision_master", "out_of_map", "timeout"}) {
    ASSERT_TRUE(s.contains(k)) << k;
    total += s[k].get<int>();
  }
  EXPECT_EQ(total, 60);
  EXPECT_EQ(s["episodes"], 60);
  EXPECT_LT(s["success_rate"].get<double>(), 0.5) << s.dump();  // most conflicts end in a collision
  EXPECT_GT(a["success_rate"].get<double>(), 0.5) << a.dump();  // climbing past the master works
}

TEST(CmdPlay, SvgShowsTheFlownPathAndTheEnd) {
  const auto svg = std::filesystem::temp_directory_path() / "wingman_cmd_play_test.svg";
  const Result r = RunPlay("--policy straight --episodes 1 --scenario middle --svg " + svg.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(svg);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("top view"), std::string::npos);
  EXPECT_NE(text.find("flown (straight)"), std::string::npos);
  EXPECT_NE(text.find("end: "), std::string::npos);
  EXPECT_NE(text.find("master 0 path"), std::string::npos);
  std::filesystem::remove(svg);
}

TEST(CmdPlay, BadInputIsRejectedWithExitStatusTwo) {
  Result r = RunPlay("--policy nonsense.wnet");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("nonsense.wnet"), std::string::npos) << r.out;
  r = RunPlay("--policy straight --scenario nowhere");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("nowhere"), std::string::npos) << r.out;
  r = RunPlay("--policy straight --episodes 0");
  EXPECT_EQ(r.status, 2) << r.out;
}

}  // namespace
