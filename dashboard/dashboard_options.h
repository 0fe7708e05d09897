// Options of `wingman dashboard` (the `dashboard` section of the config tree).
#pragma once

#include <cstdint>
#include <string>

#include "common/config.h"

namespace wingman::dashboard {

struct DashboardOptions {
  std::string host = "127.0.0.1";  // HTTP bind address; 0.0.0.0 to serve other hosts
  int64_t port = 8080;             // HTTP port; 0 picks a free one
  bool port_fallback = true;       // the port is taken: serve on a free one instead (and say so)
  bool launch = true;              // `wingman launch` starts a dashboard (--no-dashboard: off)
  bool open_browser = false;       // `wingman launch` opens the page with xdg-open (display only)
  double lost_after_s = 3.0;       // a worker with no heartbeat and no episode for this long is shown lost
  int64_t window = 100;            // episodes in the rolling return mean / outcome rates
  int64_t recent_episodes = 12;    // flown paths kept for the world view
  int64_t max_points = 20000;      // per series; older points are thinned 2:1 beyond this
  double episode_point_s = 0.1;    // episode curves: at most one point per this many seconds
  double poll_s = 0.25;            // how often run folders are re-read for new lines
  double push_s = 1.0;             // how often the workers table and world go to the page
  std::string js_dir = "/usr/share/javascript";  // Debian's libjs-chart.js and libjs-three
  std::string web_dir;  // serve the page from this folder instead of the embedded copy

  template <class V>
  void Visit(V& v) {
    v.Field("host", host, "HTTP bind address (0.0.0.0 serves other hosts)");
    v.Field("port", port, "HTTP port (0 picks a free port)", 0, 65535);
    v.Field("port_fallback", port_fallback,
            "if the port is in use, serve on a free port instead (the printed URL says which)");
    v.Field("launch", launch, "`wingman launch` starts a dashboard for its run");
    v.Field("open_browser", open_browser,
            "`wingman launch` opens the page with xdg-open when a display exists");
    v.Field("lost_after_s", lost_after_s, "seconds without a heartbeat or an episode before a worker is lost",
            0.1, 3600);
    v.Field("window", window, "episodes in the rolling return mean and outcome rates", 1, 100000);
    v.Field("recent_episodes", recent_episodes, "flown paths kept for the world view", 0, 1000);
    v.Field("max_points", max_points, "points kept per series (older ones thinned 2:1)", 100,
            10000000);
    v.Field("episode_point_s", episode_point_s,
            "episode curves: at most one point per this many seconds (the mean of the episodes "
            "since the last one; 0: a point per episode)",
            0.0, 3600);
    v.Field("poll_s", poll_s, "seconds between reads of the run folders", 0.01, 60);
    v.Field("push_s", push_s, "seconds between workers-table and world pushes", 0.05, 60);
    v.Field("js_dir", js_dir, "folder holding chart.js/ and three/ (Debian libjs-*)");
    v.Field("web_dir", web_dir, "serve the page from this folder (empty: the embedded copy)");
  }
};

}  // namespace wingman::dashboard
