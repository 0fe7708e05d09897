// The dashboard's HTTP server (cpp-httplib): the page, its libraries, a JSON snapshot, the live
// stream (server-sent events) and /metrics in the Prometheus text format. Read-only: no route
// changes the hub or reaches training.
//
//   GET /                the page (dashboard/web/, embedded at build time or from web_dir)
//   GET /static/<file>   Chart.js and three.js from Debian's libjs-chart.js / libjs-three
//   GET /api/snapshot    every run, as JSON
//   GET /events          text/event-stream: "snapshot", then "points" / "run" / "world" events
//                        as they happen and a "tick" (workers table, recent paths) every push_s
//   GET /metrics         Prometheus text exposition format 0.0.4
//
// `wingman launch` starts a dashboard as a process of its own:
//   wingman dashboard --config <run>/config.yaml --run-dir <run> --run-id <id> --record <run>
//                     --url-file <run>/dashboard.url
// and prints the URL the dashboard writes to --url-file (also the line "dashboard: <url>" on
// stdout).
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dashboard/dashboard_options.h"
#include "dashboard/hub.h"

namespace httplib {
class Server;
}

namespace wingman::dashboard {

// A file the server sends: its bytes and content type.
struct Asset {
  std::string content_type;
  std::string body;
};

// The page's files (index.html, app.js, style.css): from `web_dir` when given, else embedded.
std::map<std::string, Asset> LoadPageAssets(const std::string& web_dir);
// Chart.js and three.js (+ OrbitControls) from `js_dir`; throws std::runtime_error naming the
// missing file and its Debian package.
std::map<std::string, Asset> LoadLibraryAssets(const std::string& js_dir);

// A burst of hub events as server-sent events text. Consecutive "points" events of one run become
// one event (with the last one's id): at hundreds of episodes per second, one event per episode
// keeps the page's main thread parsing instead of drawing.
std::string EventsText(const std::vector<HubEvent>& events);

class DashboardServer {
 public:
  // Binds to options.host:options.port (port 0: any free port; a port in use: a free one when
  // options.port_fallback) and starts serving on a thread. Throws std::runtime_error if no port
  // can be bound or a library file is missing.
  DashboardServer(Hub& hub, const DashboardOptions& options);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  int port() const { return port_; }
  std::string url() const;
  void Stop();

 private:
  void Routes();

  Hub& hub_;
  const DashboardOptions options_;
  std::map<std::string, Asset> assets_;  // URL path -> file
  std::unique_ptr<httplib::Server> server_;
  std::atomic<bool> stopping_{false};
  int port_ = 0;
  std::thread thread_;
};

}  // namespace wingman::dashboard
