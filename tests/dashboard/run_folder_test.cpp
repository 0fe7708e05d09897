#include "dashboard/run_folder.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace wingman::dashboard {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("wingman-dash-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void Append(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::app) << text;
}

Hub MakeHub() { return Hub(ModelOptions{}, [] { return 1.0; }, [] { return 5.0; }); }

TEST(RunFolder, ReplaysAFinishedRunFromItsFolder) {
  Hub hub = MakeHub();
  RunFolderTail tail(WINGMAN_DASHBOARD_FIXTURE, "fixture");
  EXPECT_EQ(tail.Poll(hub), 11u);  // 4 metrics + 4 episodes + 2 statuses + world.json
  EXPECT_EQ(tail.bad_lines(), 0u) << tail.last_error();
  EXPECT_EQ(tail.Poll(hub), 0u);  // nothing new

  const json snap = hub.Snapshot(nullptr);
  ASSERT_EQ(snap["runs"].size(), 1u);
  const json& run = snap["runs"][0];
  EXPECT_EQ(run["id"], "fixture");
  EXPECT_EQ(run["live"], false);
  EXPECT_EQ(run["episodes"], 4);
  EXPECT_EQ(run["learner_version"], 5);
  EXPECT_EQ(run["world"]["buildings"].size(), 2u);
  EXPECT_EQ(run["world"]["master_paths"][0].size(), 6u);
  ASSERT_EQ(run["workers"].size(), 2u);
  EXPECT_EQ(run["workers"][0]["state"], "ended");  // a finished run shows no lost workers
  EXPECT_EQ(run["workers"][0]["samples_lost"], 0.0);
  EXPECT_EQ(run["workers"][0]["samples_rejected"], 0.0);
  EXPECT_EQ(run["workers"][1]["env_steps_per_s"], 550.0);
  EXPECT_EQ(run["recent"][0]["path"].size(), 9u);  // [[x,y,z],...] flattened to [n, 3]
  EXPECT_EQ(run["recent"][1]["class"], "goal");

  std::map<std::string, json> series;
  for (const auto& s : run["series"]) {
    std::string key = s["name"].get<std::string>();
    key.append("/").append(std::to_string(s["worker"].get<int>()));
    series[key] = s;
  }
  EXPECT_EQ(series.at("loss/-1")["v"], json({1.5, 1.0, 0.5}));
  EXPECT_EQ(series.at("loss/-1")["x"], json({1000.0, 2000.0, 3000.0}));
  // The learner sends updates/s itself: nothing derived (the eval record must not add points).
  EXPECT_EQ(series.at("updates_per_s/-1")["v"], json({10.0, 10.0, 10.0}));
  EXPECT_EQ(series.at("eval.success_rate/-1")["v"], json({0.25}));
  EXPECT_EQ(series.at("inbox.rejected.bad_shape/-1")["v"], json({0.0, 2.0, 2.0}));
  EXPECT_EQ(series.at("rejected/1")["v"], json({2.0, 2.0, 2.0}));
  EXPECT_EQ(series.count("pid/1"), 0u);  // per-worker learner figures other than losses: table only
  EXPECT_EQ(run["workers"][1]["samples_lost"], 1.0);
  EXPECT_EQ(run["workers"][1]["samples_rejected"], 2.0);
  // "wall_s" (seconds since the start) is anchored at the run's start (config.yaml's time).
  const double start = series.at("loss/-1")["t"][0].get<double>() - 1.0;
  EXPECT_GT(start, 1.6e9);
  EXPECT_DOUBLE_EQ(series.at("loss/-1")["t"][2].get<double>(), start + 5.0);
  // Rolling mean over the episodes -1, 1, 2, 0 and the final outcome rates.
  EXPECT_EQ(series.at("return_mean/-1")["v"], json({-1.0, 0.0, 2.0 / 3.0, 0.5}));
  EXPECT_EQ(series.at("rate_goal/-1")["v"].back(), 0.5);
  EXPECT_EQ(series.at("rate_collision/-1")["v"].back(), 0.25);
  EXPECT_EQ(series.at("rate_timeout/-1")["v"].back(), 0.25);
  // Episodes are placed at the sum of the workers' env steps, even though a replay has already
  // read the learner's later records.
  EXPECT_EQ(series.at("return_mean/-1")["x"], json({400.0, 900.0, 1400.0, 2000.0}));
  // Episodes keep the wall time of their line.
  EXPECT_EQ(series.at("return_mean/-1")["t"][0], 1700000001.0);
}

TEST(RunFolder, LiveTailWaitsForWholeLinesAndSeesTheRunFinish) {
  TempDir dir;
  Hub hub = MakeHub();
  RunFolderTail tail(dir.path(), "live");
  EXPECT_EQ(tail.Poll(hub), 0u);
  const std::string line =
      R"({"type":"episode","worker_id":2,"outcome":"goal","return":3.5,"env_steps":10})";
  Append(dir.path() / "episodes.jsonl", line.substr(0, 20));
  EXPECT_EQ(tail.Poll(hub), 0u);  // half a line: not yet
  Append(dir.path() / "episodes.jsonl", line.substr(20) + "\n");
  EXPECT_EQ(tail.Poll(hub), 1u);
  json run = hub.Snapshot(nullptr)["runs"][0];
  EXPECT_EQ(run["live"], true);
  EXPECT_EQ(run["episodes"], 1);
  EXPECT_EQ(run["recent"][0]["wall_time"], 5.0);  // no wall_time in the line: the wall clock

  Append(dir.path() / "metrics.jsonl", R"({"env_steps":20,"wall_time":3,"loss":0.5})" "\n");
  Append(dir.path() / "summary.json", "{}");
  EXPECT_EQ(tail.Poll(hub), 1u);
  run = hub.Snapshot(nullptr)["runs"][0];
  EXPECT_EQ(run["live"], false);
}

// The test tiers are written into summary.json after the run ends: the tail picks them up when
// the file changes, and announces them once.
TEST(RunFolder, FinishedRunShowsTheTestTiersOfItsSummary) {
  TempDir dir;
  Append(dir.path() / "config.yaml", "seed: 1\n");
  Append(dir.path() / "summary.json", R"({"stop_reason": "budget"})");
  Hub hub = MakeHub();
  RunFolderTail tail(dir.path(), "t");
  tail.Poll(hub);
  EXPECT_TRUE(hub.Snapshot(nullptr)["runs"][0]["test_tiers"].empty());
  const uint64_t before = hub.last_event_id();
  const fs::path tmp = dir.path() / "summary.json.tmp";
  Append(tmp, R"({"stop_reason": "budget", "test_tiers": [)"
              R"({"tier": "T3", "episodes": 20, "success_rate": 0.5, "ci95": [0.3, 0.7],)"
              R"( "baselines": {"straight": 0.05}}]})");
  fs::last_write_time(tmp, fs::last_write_time(dir.path() / "summary.json") + std::chrono::seconds(1));
  fs::rename(tmp, dir.path() / "summary.json");
  tail.Poll(hub);
  tail.Poll(hub);
  EXPECT_EQ(tail.bad_lines(), 0u) << tail.last_error();
  const json tiers = hub.Snapshot(nullptr)["runs"][0]["test_tiers"];
  ASSERT_EQ(tiers.size(), 1u);
  EXPECT_EQ(tiers[0]["tier"], "T3");
  EXPECT_DOUBLE_EQ(tiers[0]["baselines"]["straight"].get<double>(), 0.05);
  bool stale = false;
  const auto events = hub.WaitEvents(before, std::chrono::milliseconds(0), &stale);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, "tiers");
  EXPECT_EQ(json::parse(events[0].data)["tiers"][0]["success_rate"], 0.5);
}

TEST(RunFolder, BadLinesAreCountedAndSkipped) {
  TempDir dir;
  Append(dir.path() / "metrics.jsonl",
         "not json\n"
         R"({"type":"episode","return":1})" "\n"  // no outcome
         R"({"type":"episode","outcome":"goal","path":[[1,2]]})" "\n"  // bad point
         R"({"env_steps":5,"loss":2})" "\n"
         "[1,2]\n");
  Hub hub = MakeHub();
  RunFolderTail tail(dir.path(), "bad");
  EXPECT_EQ(tail.Poll(hub), 1u);
  EXPECT_EQ(tail.bad_lines(), 4u);
  EXPECT_NE(tail.last_error().find("metrics.jsonl"), std::string::npos);
}

TEST(RunFolder, ConvertsLinesToMessages) {
  const auto e = EpisodeFromJson(json::parse(R"({"worker":3,"outcome":"timeout","return":-2,
      "length":7,"min_separation":1.5,"path":[0,0,0,1,1,1]})"), "r");
  EXPECT_EQ(e.worker_id, 3u);
  EXPECT_EQ(e.length, 7u);
  EXPECT_FLOAT_EQ(e.episode_return, -2.0f);
  EXPECT_EQ(e.path.size(), 6u);
  // ToJson and EpisodeFromJson agree.
  const auto back = EpisodeFromJson(ToJson(e, 12.0), "r");
  EXPECT_EQ(back.outcome, "timeout");
  EXPECT_EQ(back.path, e.path);
  EXPECT_THROW(EpisodeFromJson(json::parse(R"({"outcome":"goal","length":"long"})"), "r"),
               std::invalid_argument);
  EXPECT_THROW(WorkerStatusFromJson(json::parse(R"({"env_steps":1})"), "r"), std::invalid_argument);
  EXPECT_FALSE(LearnerMetricsFromJson(json::parse(R"({"env_steps":1,"note":"x"})"), "r"));
  const auto m = LearnerMetricsFromJson(json::parse(R"({"env_steps":1,"a":{"b":2},"ok":true})"), "r");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->names, (std::vector<std::string>{"a.b", "ok"}));
}

// The world view's scenario paths (planned FM² path, first master path) survive a recorded
// episode line; a malformed one is an error naming its field.
TEST(RunFolder, EpisodeLinesKeepTheScenarioPaths) {
  EpisodeSummaryMessage e;
  e.outcome = "goal";
  e.path = {0, 0, 1, 2, 2, 1};
  e.planned_path = {0, 0, 1, 1, 1, 1, 2, 2, 1};
  e.master_path = {5, 0, 2, 0, 5, 2};
  const auto back = EpisodeFromJson(ToJson(e, 3.0), "r");
  EXPECT_EQ(back.planned_path, e.planned_path);
  EXPECT_EQ(back.master_path, e.master_path);
  const auto old = EpisodeFromJson(json::parse(R"({"outcome":"goal","path":[0,0,0,1,1,1]})"), "r");
  EXPECT_TRUE(old.planned_path.empty());  // lines recorded before the field existed
  try {
    EpisodeFromJson(json::parse(R"({"outcome":"goal","planned_path":[[1,2]]})"), "r");
    FAIL() << "a two-number point was accepted";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("planned_path"), std::string::npos) << err.what();
  }
}

// The recorder's direct writer gives the line ToJson gives: the same keys, and every number the
// same float once read back (it writes floats in their shortest form, ToJson as doubles).
TEST(RunFolder, EpisodeLineIsToJsonsLine) {
  EpisodeSummaryMessage e;
  e.run_id = "r";
  e.worker_id = 3;
  e.policy_version = 1234567890123ull;
  e.env_steps = 42;
  e.scenario = "near-\"start\"\n";  // escaped as JSON
  e.outcome = "collision_master";
  e.episode_return = -100.125f;
  e.length = 57;
  e.min_separation = 0.1f;
  e.path = {0.1f, 1e-7f, 3.4e38f, -2.5f, 1.0f / 3.0f, 69.999f};
  e.planned_path = {0, 0, 1, 1, 1, 1};
  e.master_path = {std::nanf(""), 0, 2};
  const json fast = json::parse(EpisodeLine(e, 1765657000.123456));
  const json slow = ToJson(e, 1765657000.123456);
  ASSERT_EQ(fast.size(), slow.size());
  for (const auto& [key, value] : slow.items()) {
    ASSERT_TRUE(fast.contains(key)) << key;
    if (value.is_array()) {
      ASSERT_EQ(fast[key].size(), value.size()) << key;
      for (size_t i = 0; i < value.size(); ++i) {
        if (value[i].is_null() || std::isnan(value[i].get<double>())) {  // NaN: dumped as null
          EXPECT_TRUE(fast[key][i].is_null()) << key << "[" << i << "]";
        } else {
          EXPECT_EQ(fast[key][i].get<float>(), value[i].get<float>()) << key << "[" << i << "]";
        }
      }
    } else if (value.is_number_float() && key != "wall_time") {
      EXPECT_EQ(fast[key].get<float>(), value.get<float>()) << key;
    } else {
      EXPECT_EQ(fast[key], value) << key;
    }
  }
  e.master_path = {1, 0, 2};  // (a null in a path makes the reader reject the line)
  const auto back = EpisodeFromJson(json::parse(EpisodeLine(e, 5.0)), "r");
  EXPECT_EQ(back.scenario, e.scenario);
  EXPECT_EQ(back.path, e.path);
}

TEST(RunFolder, FindsRunFoldersUnderAParent) {
  TempDir dir;
  fs::create_directories(dir.path() / "b");
  fs::create_directories(dir.path() / "a");
  fs::create_directories(dir.path() / "not-a-run");
  Append(dir.path() / "b" / "metrics.jsonl", "");
  Append(dir.path() / "a" / "config.yaml", "seed: 1\n");
  const auto found = FindRunFolders(dir.path());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].filename(), "a");
  EXPECT_EQ(FindRunFolders(dir.path() / "a").size(), 1u);
  EXPECT_THROW(FindRunFolders(dir.path() / "missing"), std::invalid_argument);
}

TEST(RunFolder, WatcherPicksUpNewRunsAndOverlaysThem) {
  TempDir dir;
  Hub hub = MakeHub();
  RunFolderWatcher watcher({dir.path()}, hub, 3600.0);  // polled by hand below
  EXPECT_EQ(watcher.runs(), 0u);
  for (const char* name : {"run-1", "run-2"}) {
    fs::create_directories(dir.path() / name);
    Append(dir.path() / name / "metrics.jsonl", R"({"env_steps":5,"loss":2})" "\n");
  }
  watcher.PollOnce();
  EXPECT_EQ(watcher.runs(), 2u);
  EXPECT_EQ(hub.RunIds(), (std::vector<std::string>{"run-1", "run-2"}));
}

}  // namespace
}  // namespace wingman::dashboard
