// The HTTP server on loopback: page, libraries, snapshot, /metrics and the live event stream.
#include "dashboard/server.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <thread>

#include "dashboard/sse.h"
#include "prometheus_parse.h"

namespace wingman::dashboard {
namespace {

using nlohmann::json;

DashboardOptions LoopbackOptions() {
  DashboardOptions o;
  o.host = "127.0.0.1";
  o.port = 0;
  o.push_s = 0.1;
  return o;
}

EpisodeSummaryMessage Episode(float ret) {
  EpisodeSummaryMessage e;
  e.run_id = "srv";
  e.outcome = "goal";
  e.episode_return = ret;
  e.path = {0, 0, 0, 1, 1, 1};
  return e;
}

TEST(DashboardServer, ServesThePageItsLibrariesAndMetrics) {
  Hub hub{ModelOptions{}};
  hub.OnEpisode(Episode(1.5));
  DashboardServer server(hub, LoopbackOptions());
  ASSERT_GT(server.port(), 0);
  httplib::Client client("127.0.0.1", server.port());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("/static/chart.min.js"), std::string::npos);
  for (const char* path :
       {"/app.js", "/charts.js", "/world.js", "/style.css", "/static/chart.min.js",
        "/static/three.min.js", "/static/OrbitControls.js"}) {
    auto res = client.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 200) << path;
    EXPECT_GT(res->body.size(), 100u) << path;
  }
  EXPECT_EQ(client.Get("/no-such-page")->status, 404);

  auto snap = client.Get("/api/snapshot");
  ASSERT_TRUE(snap);
  EXPECT_EQ(json::parse(snap->body)["runs"][0]["episodes"], 1);

  auto metrics = client.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  const auto families = testing::ParsePrometheusText(metrics->body);
  EXPECT_EQ(testing::PromValue(families, "wingman_episode_return_mean", {{"run", "srv"}}), 1.5);
}

// A burst of episodes of one run goes to the page as one "points" event holding every point, in
// order, with the last event's id; an event of another kind or run ends the burst.
TEST(DashboardServer, MergesABurstOfPointsIntoOneEvent) {
  Hub hub{ModelOptions{}};
  for (float r : {1.f, 2.f, 3.f}) hub.OnEpisode(Episode(r));
  hub.SetLive("srv", false);
  EpisodeSummaryMessage other = Episode(4.f);
  other.run_id = "other";
  hub.OnEpisode(other);
  bool stale = false;
  const auto events = hub.WaitEvents(0, std::chrono::milliseconds(0), &stale);
  SseParser parser;
  std::vector<SseMessage> got = parser.Feed(EventsText(events));
  std::vector<std::string> types;
  for (const auto& m : got) types.push_back(m.type);
  // run "srv" announced, its 3 episodes' points, not live, "other" announced, its points
  EXPECT_EQ(types, (std::vector<std::string>{"run", "points", "run", "run", "points"}));
  ASSERT_EQ(got.size(), 5u);
  const json merged = json::parse(got[1].data);
  EXPECT_EQ(merged["run"], "srv");
  std::vector<double> returns;
  for (const auto& p : merged["p"]) {
    if (p[0] == "episode_return") returns.push_back(p[4]);
  }
  EXPECT_EQ(returns, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(got[1].id, std::to_string(events[3].id));
  EXPECT_EQ(json::parse(got[4].data)["run"], "other");
}

// `wingman launch` asks for port 8080; a second dashboard on a taken port falls back to a free
// one (port_fallback), or fails with the port in the message when the fallback is off.
TEST(DashboardServer, FallsBackToAFreePortWhenItsPortIsTaken) {
  Hub hub{ModelOptions{}};
  DashboardServer first(hub, LoopbackOptions());
  DashboardOptions o = LoopbackOptions();
  o.port = first.port();
  DashboardServer second(hub, o);
  EXPECT_GT(second.port(), 0);
  EXPECT_NE(second.port(), first.port());
  EXPECT_EQ(second.url(), "http://127.0.0.1:" + std::to_string(second.port()) + "/");
  httplib::Client client("127.0.0.1", second.port());
  auto res = client.Get("/metrics");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);

  o.port_fallback = false;
  try {
    DashboardServer third(hub, o);
    FAIL() << "bound a port already in use: " << third.port();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":" + std::to_string(first.port())), std::string::npos)
        << e.what();
  }
}

TEST(DashboardServer, StreamsASnapshotThenLiveEvents) {
  Hub hub{ModelOptions{}};
  hub.OnEpisode(Episode(1.0));
  DashboardServer server(hub, LoopbackOptions());
  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(10, 0);

  SseParser parser;
  std::vector<SseMessage> got;
  std::atomic<bool> pushed{false};
  std::thread pusher;
  bool saw_points = false, saw_tick = false;
  auto res = client.Get("/events", [&](const char* data, size_t len) {
    for (auto& m : parser.Feed(std::string_view(data, len))) {
      if (m.type == "snapshot" && !pushed.exchange(true)) {
        // Once the page has its snapshot, a new episode must arrive as a "points" event.
        pusher = std::thread([&] { hub.OnEpisode(Episode(3.0)); });
      }
      if (m.type == "points") {
        const auto p = json::parse(m.data);
        for (const auto& point : p["p"]) {
          if (point[0] == "return_mean" && point[4] == 2.0) saw_points = true;
        }
      }
      if (m.type == "tick" && json::parse(m.data).contains("srv")) saw_tick = true;
      got.push_back(std::move(m));
    }
    return !(saw_points && saw_tick);  // false ends the stream
  });
  if (pusher.joinable()) pusher.join();
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got[0].type, "snapshot");
  EXPECT_EQ(json::parse(got[0].data)["runs"][0]["episodes"], 1);
  EXPECT_TRUE(saw_points);
  EXPECT_TRUE(saw_tick);
}

TEST(DashboardServer, AMissingLibraryIsAClearError) {
  Hub hub{ModelOptions{}};
  DashboardOptions o = LoopbackOptions();
  o.js_dir = "/nonexistent";
  try {
    DashboardServer server(hub, o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("libjs-chart.js"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace wingman::dashboard
