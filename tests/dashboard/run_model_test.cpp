#include "dashboard/run_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dashboard/hub.h"

namespace wingman::dashboard {
namespace {

const std::string kRun = "r";

EpisodeSummaryMessage Episode(uint32_t worker, const std::string& outcome, float ret,
                              uint64_t env_steps) {
  EpisodeSummaryMessage e;
  e.run_id = kRun;
  e.worker_id = worker;
  e.outcome = outcome;
  e.episode_return = ret;
  e.env_steps = env_steps;
  e.length = 10;
  e.path = {0, 0, 0, 1, 1, 1};
  return e;
}

WorkerStatusMessage Status(uint32_t worker, uint64_t policy_version, uint64_t env_steps) {
  WorkerStatusMessage s;
  s.run_id = kRun;
  s.worker_id = worker;
  s.pid = 1000 + worker;
  s.policy_version = policy_version;
  s.env_steps = env_steps;
  s.env_steps_per_s = 100.0 * (worker + 1);
  return s;
}

TEST(RunModel, RollingMeanStdAndRatesCoverTheLastWindowOnly) {
  ModelOptions o;
  o.window = 4;
  RunModel m("r", o);
  // Returns 10, 20 (dropped by the window), then 1, 2, 3, 4.
  m.OnEpisode(Episode(0, "collision_building", 10, 1), 0);
  m.OnEpisode(Episode(0, "collision_master", 20, 2), 0);
  m.OnEpisode(Episode(0, "goal", 1, 3), 0);
  m.OnEpisode(Episode(0, "goal", 2, 4), 0);
  m.OnEpisode(Episode(0, "timeout", 3, 5), 0);
  m.OnEpisode(Episode(0, "collision_master", 4, 6), 0);
  EXPECT_DOUBLE_EQ(m.return_mean(), 2.5);
  // Population std of {1, 2, 3, 4} = sqrt(1.25).
  EXPECT_NEAR(m.return_std(), std::sqrt(1.25), 1e-9);
  EXPECT_DOUBLE_EQ(m.rate("goal"), 0.5);
  EXPECT_DOUBLE_EQ(m.rate("collision"), 0.25);  // both collision kinds count as one class
  EXPECT_DOUBLE_EQ(m.rate("timeout"), 0.25);
  EXPECT_DOUBLE_EQ(m.rate("out_of_map"), 0.0);
  EXPECT_EQ(m.episodes(), 6u);
  EXPECT_EQ(m.outcome_counts().at("collision_master"), 2u);
  // The curve of the rolling mean got one point per episode; its last point is the mean.
  const auto& mean = m.series().at({"return_mean", kNoWorker});
  ASSERT_EQ(mean.size(), 6u);
  EXPECT_DOUBLE_EQ(mean.back().value, 2.5);
  EXPECT_DOUBLE_EQ(mean[0].value, 10.0);
  EXPECT_DOUBLE_EQ(m.series().at({"rate_goal", kNoWorker}).back().value, 0.5);
}

// episode_point_period_s: one point per period of wall time, holding the mean return and length
// and the smallest separation of the episodes since the last point; the rolling statistics and
// the outcome counts still see every episode.
TEST(RunModel, EpisodeCurvesGetOnePointPerPeriod) {
  ModelOptions o;
  o.window = 100;
  o.episode_point_period_s = 1.0;
  RunModel m("r", o);
  auto episode = [](float ret, float sep, uint32_t length) {
    EpisodeSummaryMessage e = Episode(0, "goal", ret, 1);
    e.min_separation = sep;
    e.length = length;
    return e;
  };
  EXPECT_EQ(m.OnEpisode(episode(1, 5, 10), 0.0).size(), 9u);  // the first point at once
  EXPECT_TRUE(m.OnEpisode(episode(2, 3, 20), 0.3).empty());
  EXPECT_TRUE(m.OnEpisode(episode(3, 4, 30), 0.9).empty());
  EXPECT_EQ(m.OnEpisode(episode(7, 6, 50), 1.2).size(), 9u);  // 2, 3, 7 since the last point
  const auto& ret = m.series().at({"episode_return", kNoWorker});
  ASSERT_EQ(ret.size(), 2u);
  EXPECT_DOUBLE_EQ(ret[0].value, 1.0);
  EXPECT_DOUBLE_EQ(ret[1].value, 4.0);
  EXPECT_DOUBLE_EQ(m.series().at({"episode_length", kNoWorker})[1].value, 100.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.series().at({"min_separation", kNoWorker})[1].value, 3.0);
  EXPECT_DOUBLE_EQ(m.series().at({"return_mean", kNoWorker})[1].value, 13.0 / 4.0);
  EXPECT_EQ(m.episodes(), 4u);
}

TEST(RunModel, RecentEpisodesKeepTheNewestPaths) {
  ModelOptions o;
  o.recent_episodes = 2;
  RunModel m("r", o);
  for (int i = 0; i < 5; ++i) m.OnEpisode(Episode(0, "goal", static_cast<float>(i), i), i);
  ASSERT_EQ(m.recent().size(), 2u);
  EXPECT_FLOAT_EQ(m.recent().front().episode.episode_return, 3.0f);
  EXPECT_FLOAT_EQ(m.recent().back().episode.episode_return, 4.0f);
  EXPECT_EQ(m.recent_version(), 5u);
  EXPECT_EQ(m.RecentJson()[1]["path"].size(), 6u);
  // The scenario's planned and master paths go to the page with the flown one.
  EpisodeSummaryMessage e = Episode(0, "goal", 5.0f, 5);
  e.planned_path = {0, 0, 1, 4, 4, 1, 8, 8, 1};
  e.master_path = {8, 0, 2, 0, 8, 2};
  m.OnEpisode(e, 5);
  EXPECT_EQ(m.RecentJson()[1]["planned_path"], nlohmann::json::parse("[0,0,1,4,4,1,8,8,1]"));
  EXPECT_EQ(m.RecentJson()[1]["master_path"].size(), 6u);
  EXPECT_TRUE(m.RecentJson()[0]["planned_path"].empty());
}

TEST(RunModel, WorkerTurnsLostAfterSilenceAndBackOnAHeartbeat) {
  ModelOptions o;
  o.lost_after_s = 3.0;
  RunModel m("r", o);
  m.OnWorkerStatus(Status(0, 1, 100), /*now=*/10.0);
  m.OnWorkerStatus(Status(1, 1, 100), /*now=*/10.0);
  EXPECT_FALSE(m.UpdateLiveness(12.9));
  EXPECT_FALSE(m.workers().at(0).lost);
  m.OnWorkerStatus(Status(1, 2, 200), /*now=*/12.0);  // worker 1 keeps beating
  EXPECT_TRUE(m.UpdateLiveness(13.5));              // worker 0 silent for 3.5 s
  EXPECT_TRUE(m.workers().at(0).lost);
  EXPECT_FALSE(m.workers().at(1).lost);
  EXPECT_EQ(m.workers().at(0).times_lost, 1u);
  EXPECT_EQ(m.WorkersJson(13.5)[0]["state"], "lost");
  EXPECT_EQ(m.WorkersJson(13.5)[1]["state"], "alive");
  EXPECT_FALSE(m.UpdateLiveness(14.0));  // no new transition
  m.OnWorkerStatus(Status(0, 2, 300), /*now=*/20.0);
  EXPECT_FALSE(m.workers().at(0).lost);
  EXPECT_EQ(m.WorkersJson(20.0)[0]["state"], "alive");
  // A finished run has no liveness.
  m.set_live(false);
  EXPECT_FALSE(m.UpdateLiveness(1000.0));
  EXPECT_EQ(m.WorkersJson(1000.0)[0]["state"], "ended");
}

// A heartbeat sent while a write is held back by the learner carries a rate of 0 (no env step
// since the previous heartbeat). The table's rate comes from the counters: 1000 steps a second.
TEST(RunModel, WorkerRateComesFromTheHeartbeatCountersNotTheirOwnFigure) {
  ModelOptions o;
  o.rate_window_s = 2.0;
  RunModel m("r", o);
  auto beat = [&](uint32_t worker, double wall, uint64_t steps, double own_rate) {
    WorkerStatusMessage s = Status(worker, 1, steps);
    s.wall_time = wall;
    s.env_steps_per_s = own_rate;
    m.OnWorkerStatus(s, /*now=*/wall - 1000.0);  // the worker's clock, not the dashboard's
  };
  beat(0, 1000.0, 0, 250.0);
  EXPECT_DOUBLE_EQ(m.workers().at(0).env_steps_per_s, 250.0);  // one heartbeat: its own figure
  beat(0, 1000.5, 500, 0.0);
  beat(0, 1000.6, 500, 0.0);
  beat(0, 1001.0, 1000, 0.0);
  EXPECT_DOUBLE_EQ(m.workers().at(0).env_steps_per_s, 1000.0);  // 1000 steps in 1 s
  EXPECT_DOUBLE_EQ(m.WorkersJson(1.0)[0]["env_steps_per_s"].get<double>(), 1000.0);
  EXPECT_DOUBLE_EQ(m.series().at({"env_steps_per_s", 0}).back().value, 1000.0);
  // From t = 1001 on 3000 steps a second: after the 2 s window only the new speed is left.
  for (int k = 1; k <= 6; ++k) beat(0, 1001.0 + 0.5 * k, 1000 + 1500 * k, 0.0);
  EXPECT_DOUBLE_EQ(m.workers().at(0).env_steps_per_s, 3000.0);
  // A second worker adds its rate to the run's sum of heartbeats.
  beat(1, 1003.0, 0, 0.0);
  beat(1, 1004.0, 400, 0.0);
  EXPECT_DOUBLE_EQ(m.workers().at(1).env_steps_per_s, 400.0);
  EXPECT_DOUBLE_EQ(m.workers_env_steps_per_s(), 3400.0);
  // Restarted (new incarnation, counters from 0): the old window does not give a negative rate.
  WorkerStatusMessage restarted = Status(0, 1, 50);
  restarted.incarnation = 2;
  restarted.wall_time = 1005.0;
  restarted.env_steps_per_s = 0.0;
  m.OnWorkerStatus(restarted, 5.0);
  EXPECT_DOUBLE_EQ(m.workers().at(0).env_steps_per_s, 0.0);
  restarted.wall_time = 1006.0;
  restarted.env_steps = 850;
  m.OnWorkerStatus(restarted, 6.0);
  EXPECT_DOUBLE_EQ(m.workers().at(0).env_steps_per_s, 800.0);
}

// summary.json's test tiers, in the page's compact form; entries without a tier name are skipped.
TEST(RunModel, TestTiersKeepWhatThePageDraws) {
  const nlohmann::json tiers = nlohmann::json::parse(R"([
    {"tier": "T2", "description": "new setups", "episodes": 40, "success_rate": 0.625,
     "ci95": [0.47, 0.76], "goal": 25, "by_place": {"crossing": {"episodes": 40}},
     "baselines": {"straight": 0.1, "avoider": 0.3}, "parts": [{"name": "x"}]},
    {"description": "no name"},
    {"tier": "T3", "episodes": 0}])");
  RunModel m("r", ModelOptions{});
  EXPECT_TRUE(m.Snapshot(0)["test_tiers"].empty());
  m.SetTestTiers(tiers);
  const nlohmann::json snap = m.Snapshot(0)["test_tiers"];
  ASSERT_EQ(snap.size(), 2u);
  EXPECT_EQ(snap[0]["tier"], "T2");
  EXPECT_DOUBLE_EQ(snap[0]["success_rate"].get<double>(), 0.625);
  EXPECT_DOUBLE_EQ(snap[0]["ci95"][1].get<double>(), 0.76);
  EXPECT_DOUBLE_EQ(snap[0]["baselines"]["avoider"].get<double>(), 0.3);
  EXPECT_FALSE(snap[0].contains("parts"));
  EXPECT_TRUE(snap[1]["success_rate"].is_null());  // no episodes: no rate
}

TEST(RunModel, LiveEpisodesKeepABusyWorkerAliveWhenItsHeartbeatIsLate) {
  double now = 100.0;
  Hub hub(ModelOptions{}, [&] { return now; }, [] { return 0.0; });
  hub.OnWorkerStatus(Status(3, 0, 0));
  std::map<std::string, uint64_t> sent;
  now = 102.5;
  hub.OnEpisode(Episode(3, "goal", 1.0f, 4));  // live (DDS) by default
  now = 105.0;  // 5 s since the heartbeat, 2.5 s since the episode
  auto tick = hub.Tick(&sent);
  EXPECT_EQ(tick["r"]["workers"][0]["state"], "alive");
  EXPECT_NEAR(tick["r"]["workers"][0]["heartbeat_age_s"].get<double>(), 2.5, 1e-9);
  // A replayed episode (from the run folder) says nothing about now.
  hub.OnEpisode(Episode(3, "goal", 1.0f, 4), 105.0, Source::kFolder);
  now = 106.0;
  tick = hub.Tick(&sent);
  EXPECT_EQ(tick["r"]["workers"][0]["state"], "lost");
  // An episode of a worker never heard of by heartbeat makes no live row.
  hub.OnEpisode(Episode(7, "goal", 1.0f, 4));
  tick = hub.Tick(&sent);
  for (const auto& w : tick["r"]["workers"]) {
    if (w["worker"] == 7) EXPECT_EQ(w["state"], "unknown");
  }
}

TEST(RunModel, HubUsesItsInjectedClockForLiveness) {
  double now = 100.0;
  Hub hub(ModelOptions{}, [&] { return now; }, [] { return 0.0; });
  hub.OnWorkerStatus(Status(3, 0, 0));
  std::map<std::string, uint64_t> sent;
  EXPECT_EQ(hub.Tick(&sent)["r"]["workers"][0]["state"], "alive");
  now += 3.5;
  const auto tick = hub.Tick(&sent);
  EXPECT_EQ(tick["r"]["workers"][0]["state"], "lost");
  EXPECT_NEAR(tick["r"]["workers"][0]["heartbeat_age_s"].get<double>(), 3.5, 1e-9);
}

TEST(RunModel, PolicyLagAndLearnerMetrics) {
  RunModel m("r", ModelOptions{});
  LearnerMetricsMessage lm;
  lm.run_id = "r";
  lm.version = 7;
  lm.updates = 100;
  lm.env_steps = 5000;
  lm.wall_time = 10.0;
  lm.names = {"loss", "epsilon", "worker.2.lost_batches", "worker.2.rejected"};
  lm.values = {0.5, 0.1, 3, 1};
  m.OnLearnerMetrics(lm);
  lm.updates = 300;
  lm.wall_time = 12.0;
  lm.env_steps = 6000;
  lm.values = {0.25, 0.05, 4, 1};
  m.OnLearnerMetrics(lm);
  EXPECT_DOUBLE_EQ(m.learner_latest().at("loss"), 0.25);
  EXPECT_DOUBLE_EQ(m.learner_latest().at("updates_per_s"), 100.0);  // (300 - 100) / (12 - 10)
  EXPECT_EQ(m.series().at({"loss", kNoWorker}).size(), 2u);
  EXPECT_DOUBLE_EQ(m.series().at({"loss", kNoWorker}).back().env_steps, 6000.0);
  EXPECT_DOUBLE_EQ(*m.workers().at(2).samples_lost, 4.0);
  EXPECT_DOUBLE_EQ(*m.workers().at(2).samples_rejected, 1.0);
  EXPECT_EQ(m.series().count({"lost_batches", 2}), 1u);

  m.OnWorkerStatus(Status(2, 4, 1000), 1.0);
  EXPECT_EQ(m.workers().at(2).policy_lag, 3u);  // learner at 7, worker acting with 4
  EXPECT_DOUBLE_EQ(m.series().at({"policy_lag", 2}).back().value, 3.0);
  EXPECT_DOUBLE_EQ(m.series().at({"env_steps_per_s", 2}).back().value, 300.0);
}

TEST(RunModel, EpisodeStepsAddUpOverWorkers) {
  RunModel m("r", ModelOptions{});
  m.OnEpisode(Episode(0, "goal", 1, 100), 0);
  m.OnEpisode(Episode(1, "goal", 1, 50), 0);
  m.OnEpisode(Episode(0, "goal", 1, 200), 0);
  EXPECT_DOUBLE_EQ(m.env_steps(), 250.0);
  EXPECT_DOUBLE_EQ(m.series().at({"return_mean", kNoWorker}).back().env_steps, 250.0);
}

TEST(RunModel, LongSeriesAreThinnedKeepingTheNewestPoint) {
  ModelOptions o;
  o.max_points = 100;
  RunModel m("r", o);
  LearnerMetricsMessage lm;
  lm.run_id = "r";
  lm.names = {"loss", "updates_per_s"};
  for (int i = 0; i < 1000; ++i) {
    lm.env_steps = static_cast<uint64_t>(i);
    lm.values = {static_cast<double>(i), 1.0};
    m.OnLearnerMetrics(lm);
  }
  const auto& loss = m.series().at({"loss", kNoWorker});
  EXPECT_LE(loss.size(), 100u);
  EXPECT_GE(loss.size(), 50u);
  EXPECT_DOUBLE_EQ(loss.front().value, 0.0);
  EXPECT_DOUBLE_EQ(loss.back().value, 999.0);
  for (size_t i = 1; i < loss.size(); ++i) EXPECT_LT(loss[i - 1].env_steps, loss[i].env_steps);
}

TEST(RunModel, BadOptionsAreRejected) {
  ModelOptions o;
  o.window = 0;
  EXPECT_THROW(RunModel("r", o), std::invalid_argument);
}

TEST(Hub, EventsAreNumberedAndAStaleReaderIsTold) {
  Hub hub(ModelOptions{}, [] { return 0.0; }, [] { return 0.0; }, /*max_events=*/4);
  bool stale = true;
  EXPECT_TRUE(hub.WaitEvents(0, std::chrono::milliseconds(0), &stale).empty());
  EXPECT_FALSE(stale);
  hub.OnEpisode(Episode(0, "goal", 1, 1));  // "run" + "points"
  auto events = hub.WaitEvents(0, std::chrono::milliseconds(0), &stale);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].type, "run");
  EXPECT_EQ(events[1].type, "points");
  EXPECT_EQ(events[1].id, 2u);
  const auto points = nlohmann::json::parse(events[1].data);
  EXPECT_EQ(points["run"], "r");
  EXPECT_GE(points["p"].size(), 3u);
  for (int i = 0; i < 5; ++i) hub.OnEpisode(Episode(0, "goal", 1, 2 + i));
  events = hub.WaitEvents(0, std::chrono::milliseconds(0), &stale);
  EXPECT_TRUE(stale);
  EXPECT_TRUE(events.empty());
  uint64_t last = 0;
  const auto snap = hub.Snapshot(&last);
  EXPECT_EQ(last, 7u);
  EXPECT_EQ(snap["runs"][0]["episodes"], 6);
  events = hub.WaitEvents(last - 1, std::chrono::milliseconds(0), &stale);
  EXPECT_FALSE(stale);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].id, 7u);
}

}  // namespace
}  // namespace wingman::dashboard

namespace wingman::dashboard {
namespace {

TEST(Hub, ARunHeardTwiceIsCountedOnce) {
  Hub hub(ModelOptions{}, [] { return 0.0; }, [] { return 0.0; });
  hub.AddFolderRun("r");
  EpisodeSummaryMessage e;
  e.run_id = "r";
  e.outcome = "goal";
  hub.OnEpisode(e, 1.0, Source::kLive);    // first source of episodes: owns them
  hub.OnEpisode(e, 1.0, Source::kFolder);  // the recorded copy read back from the folder
  LearnerMetricsMessage m;
  m.run_id = "r";
  m.names = {"loss"};
  m.values = {1.0};
  hub.OnLearnerMetrics(m, Source::kLive);  // the folder's metrics.jsonl is preferred
  hub.OnLearnerMetrics(m, Source::kFolder);
  const auto run = hub.Snapshot(nullptr)["runs"][0];
  EXPECT_EQ(run["episodes"], 1);
  EXPECT_EQ(hub.dropped_duplicates(), 2u);
  for (const auto& s : run["series"]) {
    if (s["name"] == "loss") {
      EXPECT_EQ(s["v"].size(), 1u);
    }
  }
}

}  // namespace
}  // namespace wingman::dashboard
