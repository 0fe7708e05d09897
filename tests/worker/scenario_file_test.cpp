// worker/scenario_file.h: a planned set read back is the set that was written, bit for bit (so a
// worker program flies the episodes its planner made), and every kind of damage is refused with
// the byte offset and the value.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "planner/scenario_generator.h"
#include "worker/env_batch.h"
#include "worker/scenario_file.h"

namespace wingman::worker {
namespace {

using planner::Scenario;

const std::vector<Scenario>& Planned() {  // two maps: the training city and a held-out one
  static const std::vector<Scenario> set = [] {
    planner::ScenarioOptions o = planner::ScenarioOptions::Small();
    o.held_out_maps = {"city:seed=1001"};
    planner::ScenarioLibrary lib(o, 3);
    std::vector<Scenario> s = lib.Train();
    const auto& other = lib.Get(planner::ScenarioSet::kHeldOutMaps);
    s.insert(s.end(), other.begin(), other.end());
    return s;
  }();
  return set;
}

std::string Bytes(const std::vector<Scenario>& s) {
  std::ostringstream out;
  WriteScenarios(s, out);
  return out.str();
}

std::vector<Scenario> Parse(const std::string& bytes) {
  std::istringstream in(bytes);
  return ReadScenarios(in, "set.bin");
}

bool SamePath(const planner::Path& a, const planner::Path& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0);
}

TEST(ScenarioFile, ReadsBackBitForBitWithMapsShared) {
  const std::vector<Scenario>& in = Planned();
  ASSERT_GT(in.size(), 4u);
  const std::vector<Scenario> out = Parse(Bytes(in));
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const Scenario &a = in[i], &b = out[i];
    EXPECT_EQ(a.map_id, b.map_id);
    EXPECT_EQ(a.map->occupancy(), b.map->occupancy());
    EXPECT_EQ(a.map->nx(), b.map->nx());
    EXPECT_EQ(a.map->cell_size(), b.map->cell_size());
    EXPECT_EQ(a.clearance->values, b.clearance->values);
    EXPECT_EQ(a.start, b.start);
    EXPECT_EQ(a.goal, b.goal);
    EXPECT_EQ(a.place, b.place);
    EXPECT_EQ(a.conflict_point, b.conflict_point);
    EXPECT_EQ(a.conflict_arclength, b.conflict_arclength);
    EXPECT_TRUE(SamePath(a.slave_path, b.slave_path)) << i;
    EXPECT_TRUE(SamePath(a.slave_raw_path, b.slave_raw_path)) << i;
    ASSERT_EQ(a.masters.size(), b.masters.size());
    for (size_t m = 0; m < a.masters.size(); ++m) {
      EXPECT_TRUE(SamePath(a.masters[m].path, b.masters[m].path));
      EXPECT_EQ(a.masters[m].speed, b.masters[m].speed);
      EXPECT_EQ(a.masters[m].start_offset, b.masters[m].start_offset);
    }
    // Scenarios that shared a map (and its clearance) share it again; others do not.
    for (size_t j = 0; j < i; ++j) {
      EXPECT_EQ(a.map == in[j].map, b.map == out[j].map);
      EXPECT_EQ(a.clearance == in[j].clearance, b.clearance == out[j].clearance);
    }
  }
  EXPECT_NE(out.front().map, out.back().map);  // both maps made it
  EXPECT_EQ(Bytes(out), Bytes(in));            // and writing again gives the same file
}

TEST(ScenarioFile, TheSetReadBackFliesTheSameEpisodes) {
  EnvOptions eo;
  auto a = MakeEnvScenarios(Planned(), eo);
  auto b = MakeEnvScenarios(Parse(Bytes(Planned())), eo);
  EnvBatch x(a, 8, 11, ScenarioOrder::kRandom), y(b, 8, 11, ScenarioOrder::kRandom);
  x.Reset(), y.Reset();
  std::vector<int32_t> actions(8);
  for (int t = 0; t < 400; ++t) {
    for (int e = 0; e < 8; ++e) actions[e] = (t * 7 + e * 3) % kNumActions;
    x.Step(actions), y.Step(actions);
    ASSERT_EQ(0, std::memcmp(x.obs(), y.obs(), sizeof(float) * 8 * x.obs_dim())) << "step " << t;
    ASSERT_EQ(0, std::memcmp(x.reward(), y.reward(), sizeof(float) * 8)) << "step " << t;
  }
}

void ExpectRefused(const std::string& bytes, const std::string& needle) {
  try {
    Parse(bytes);
    ADD_FAILURE() << "accepted; expected an error with '" << needle << "'";
  } catch (const ScenarioFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("set.bin: byte "), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(ScenarioFile, DamageIsRefusedWithTheOffsetAndTheValue) {
  const std::vector<Scenario> one(Planned().begin(), Planned().begin() + 1);
  const std::string good = Bytes(one);
  ASSERT_NO_THROW(Parse(good));
  // Cut anywhere: never accepted, never a crash.
  for (size_t n = 0; n < good.size(); n += std::max<size_t>(1, good.size() / 97)) {
    ExpectRefused(good.substr(0, n), "");
  }
  ExpectRefused(good.substr(0, good.size() - 1), "end marker");
  ExpectRefused(good + "x", "1 bytes after the end marker");
  std::string bad = good;
  bad[0] = 'X';
  ExpectRefused(bad, "not a Wingman scenario file");
  bad = good;  // the first map's nx (after the magic and the map count)
  const int32_t nx = -5;
  std::memcpy(&bad[12], &nx, 4);
  ExpectRefused(bad, "map nx = -5");
  bad = good;  // a huge map count
  const uint32_t maps = 4000000;
  std::memcpy(&bad[8], &maps, 4);
  ExpectRefused(bad, "maps = 4000000");
  bad = good;  // an occupancy value other than 0 or 1 (first cell, after nx ny nz and cell size)
  bad[12 + 12 + 8] = 7;
  ExpectRefused(bad, "occupancy holds 7");
  // A NaN in the last master path point: the last 8 bytes before the end marker are the master's
  // start offset, the 8 before them its speed, and the 24 before them that point.
  bad = good;
  const double nan = std::nan("");
  std::memcpy(&bad[good.size() - 8 - 16 - 24], &nan, 8);
  ExpectRefused(bad, "master path is not finite");
  bad = good;
  const double inf = std::numeric_limits<double>::infinity();
  std::memcpy(&bad[good.size() - 8 - 16], &inf, 8);
  ExpectRefused(bad, "master speed is inf");
}

TEST(ScenarioFile, WritingAScenarioWithoutAMapIsRefused) {
  std::vector<Scenario> s(Planned().begin(), Planned().begin() + 2);
  s[1].map = nullptr;
  std::ostringstream out;
  EXPECT_THROW(WriteScenarios(s, out), ScenarioFileError);
}

TEST(ScenarioFile, AMemoryFileHandsTheSetOverByDescriptor) {
  const int fd = WriteScenarioMemoryFile(Planned());
  ASSERT_GE(fd, 0);
  const std::vector<Scenario> back = TakeScenarioFile(fd);
  ASSERT_EQ(back.size(), Planned().size());
  for (size_t i = 0; i < back.size(); ++i) EXPECT_TRUE(SamePath(back[i].slave_path, Planned()[i].slave_path)) << i;
  EXPECT_THROW(TakeScenarioFile(fd), ScenarioFileError);  // closed once read
}

}  // namespace
}  // namespace wingman::worker
