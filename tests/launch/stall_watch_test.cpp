// The launcher's choice of workers to restart from the learner's records (launch/stall_watch.h):
// hand-made records, no process.
#include "launch/stall_watch.h"

#include <gtest/gtest.h>

#include <vector>

namespace wingman::launch {
namespace {

using nlohmann::json;

json Record(double wall_s, const std::vector<json>& workers) {
  json record = {{"type", "learner"}, {"wall_s", wall_s}};
  record["inbox"]["workers"] = workers;  // an array, also of one
  return record;
}

json Worker(uint32_t id, const char* state, uint64_t pid) {
  return {
      {"id", id}, {"state", state}, {"pid", pid}, {"data_age_s", 25.0}, {"heartbeat_age_s", 0.2}};
}

TEST(StallWatch, RestartsTheStalledProcessOnce) {
  StallWatch watch;
  const std::map<uint32_t, Supervisor::RunningWorker> running{{0, {100, 1}}, {1, {101, 1}}};
  const json r = Record(50, {Worker(0, "alive", 100), Worker(1, "stalled", 101)});
  const auto v = watch.Check(r, running, 60);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].id, 1u);
  EXPECT_NE(v[0].reason.find("stalled"), std::string::npos) << v[0].reason;
  // The next records still show it stalled until its restart is heard of: not again.
  EXPECT_TRUE(watch.Check(Record(51, {Worker(1, "stalled", 101)}), running, 61).empty());
}

TEST(StallWatch, LostAndAliveWorkersAreLeftAlone) {
  StallWatch watch;
  const std::map<uint32_t, Supervisor::RunningWorker> running{{0, {100, 1}}, {1, {101, 1}}};
  EXPECT_TRUE(
      watch.Check(Record(50, {Worker(0, "alive", 100), Worker(1, "lost", 101)}), running, 60)
          .empty());
}

// The record still names the process that stalled: its replacement is given time to start and be
// heard of, then restarted again if it never is.
TEST(StallWatch, AReplacementNeverHeardOfIsRestartedAfterUnheardAfter) {
  StallWatchOptions o;
  o.unheard_after_s = 100;
  StallWatch watch(o);
  const std::map<uint32_t, Supervisor::RunningWorker> running{{1, {202, 1000}}};
  double wall = 0;
  for (double now = 1000; now <= 1100; now += 1) {
    EXPECT_TRUE(watch.Check(Record(++wall, {Worker(1, "stalled", 101)}), running, now).empty())
        << now;
  }
  const auto v = watch.Check(Record(++wall, {Worker(1, "stalled", 101)}), running, 1101);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].id, 1u);
  EXPECT_TRUE(watch.Check(Record(++wall, {Worker(1, "stalled", 101)}), running, 1102).empty());
}

// A learner that stopped writing records (hung, lingering at the end) is no judge.
TEST(StallWatch, StaleRecordsAreNotActedUpon) {
  StallWatchOptions o;
  o.record_fresh_s = 10;
  StallWatch watch(o);
  const std::map<uint32_t, Supervisor::RunningWorker> running{{0, {100, 1}}};
  EXPECT_TRUE(watch.Check(Record(50, {Worker(0, "alive", 100)}), running, 100).empty());
  EXPECT_TRUE(watch.Check(Record(50, {Worker(0, "stalled", 100)}), running, 111).empty());
  EXPECT_EQ(watch.Check(Record(51, {Worker(0, "stalled", 100)}), running, 112).size(), 1u);
}

TEST(StallWatch, NoRecordAndNoRunningWorkerAskForNothing) {
  StallWatch watch;
  EXPECT_TRUE(watch.Check(json(), {}, 1).empty());
  EXPECT_TRUE(watch.Check(Record(1, {Worker(0, "stalled", 100)}), {}, 2).empty());
  EXPECT_THROW(StallWatch(StallWatchOptions{0, 10}), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::launch
