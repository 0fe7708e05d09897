#include "dashboard/server.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dashboard/sse.h"
#include "dashboard/web_assets.h"

namespace wingman::dashboard {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string ContentType(const std::string& name) {
  auto ends = [&](const char* ext) {
    const std::string e = ext;
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::string EventsText(const std::vector<HubEvent>& events) {
  std::string out;
  for (size_t i = 0; i < events.size();) {
    const HubEvent& e = events[i];
    size_t j = i + 1;
    if (e.type == "points" && !e.run.empty()) {
      while (j < events.size() && events[j].type == "points" && events[j].run == e.run) ++j;
    }
    if (j == i + 1) {
      out += SseEvent(e.type, e.data, e.id);
    } else {
      std::string data = "{\"run\":" + json(e.run).dump() + ",\"p\":[";
      for (size_t k = i; k < j; ++k) {
        if (k > i && !events[k].points.empty()) data += ',';
        data += events[k].points;
      }
      data += "]}";
      out += SseEvent("points", data, events[j - 1].id);
    }
    i = j;
  }
  return out;
}

namespace {

constexpr const char* kPageFiles[] = {"index.html", "app.js", "charts.js", "world.js", "style.css"};

}  // namespace

std::map<std::string, Asset> LoadPageAssets(const std::string& web_dir) {
  std::map<std::string, Asset> out;
  for (const char* name : kPageFiles) {
    std::string body;
    if (!web_dir.empty()) {
      body = ReadFile(fs::path(web_dir) / name);
    } else {
      const auto* embedded = FindEmbeddedWebFile(name);
      if (!embedded) throw std::logic_error(std::string("page file not embedded: ") + name);
      body.assign(embedded->data, embedded->size);
    }
    out[std::string("/").append(name)] = {ContentType(name), std::move(body)};
  }
  out["/"] = out["/index.html"];
  return out;
}

std::map<std::string, Asset> LoadLibraryAssets(const std::string& js_dir) {
  struct Lib {
    const char* url;
    const char* file;
    const char* package;
  };
  const Lib libs[] = {
      {"/static/chart.min.js", "chart.js/chart.min.js", "libjs-chart.js"},
      {"/static/three.min.js", "three/three.min.js", "libjs-three"},
      {"/static/OrbitControls.js", "three/examples/js/controls/OrbitControls.js", "libjs-three"},
  };
  std::map<std::string, Asset> out;
  for (const auto& lib : libs) {
    const fs::path path = fs::path(js_dir) / lib.file;
    if (!fs::exists(path)) {
      throw std::runtime_error("dashboard: '" + path.string() + "' is missing; install Debian's " +
                               lib.package + " (deploy/lib.sh lists it) or set dashboard.js_dir");
    }
    out[lib.url] = {ContentType(lib.file), ReadFile(path)};
  }
  return out;
}

DashboardServer::DashboardServer(Hub& hub, const DashboardOptions& options)
    : hub_(hub), options_(options), server_(std::make_unique<httplib::Server>()) {
  assets_ = LoadPageAssets(options_.web_dir);
  assets_.merge(LoadLibraryAssets(options_.js_dir));
  // Each open page holds one connection (its event stream) on a pool thread.
  server_->new_task_queue = [] { return new httplib::ThreadPool(64); };
  // cpp-httplib's default socket options add SO_REUSEPORT, with which a second dashboard binds a
  // port already in use and silently shares its connections; SO_REUSEADDR alone only lets a
  // restarted dashboard reuse its port at once (TIME_WAIT), so a taken port is detected.
  server_->set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  Routes();
  if (options_.port == 0) {
    port_ = server_->bind_to_any_port(options_.host);
    if (port_ <= 0) throw std::runtime_error("dashboard: cannot bind to " + options_.host);
  } else {
    if (server_->bind_to_port(options_.host, static_cast<int>(options_.port))) {
      port_ = static_cast<int>(options_.port);
    } else if (options_.port_fallback) {
      port_ = server_->bind_to_any_port(options_.host);
      if (port_ <= 0) throw std::runtime_error("dashboard: cannot bind to " + options_.host);
      spdlog::warn("dashboard: port {} on {} is in use; serving on the free port {}", options_.port,
                   options_.host, port_);
    } else {
      throw std::runtime_error("dashboard: cannot bind to " + options_.host + ":" +
                               std::to_string(options_.port) +
                               " (in use? try --port 0 or dashboard.port_fallback=true)");
    }
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() before its listen loop has started is lost (the loop then runs forever and
  // Stop() would hang joining it): return only once the server is running.
  while (!server_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

DashboardServer::~DashboardServer() { Stop(); }

void DashboardServer::Stop() {
  if (stopping_.exchange(true)) return;
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string DashboardServer::url() const {
  const std::string host = options_.host == "0.0.0.0" ? "127.0.0.1" : options_.host;
  return "http://" + host + ":" + std::to_string(port_) + "/";
}

void DashboardServer::Routes() {
  for (const auto& [path, asset] : assets_) {
    const Asset* a = &asset;
    server_->Get(path, [a](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(a->body, a->content_type);
    });
  }
  server_->Get("/api/snapshot", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(hub_.Snapshot(nullptr).dump(), "application/json");
  });
  server_->Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(hub_.Prometheus(), "text/plain; version=0.0.4; charset=utf-8");
  });
  server_->Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    struct Stream {
      bool started = false;
      uint64_t last = 0;
      std::map<std::string, uint64_t> sent;
      std::chrono::steady_clock::time_point next_tick, last_write;
    };
    auto st = std::make_shared<Stream>();
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    const auto push = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(options_.push_s));
    res.set_chunked_content_provider(
        "text/event-stream", [this, st, push](size_t, httplib::DataSink& sink) {
          using clock = std::chrono::steady_clock;
          if (stopping_ || hub_.stopped()) {
            sink.done();
            return true;
          }
          std::string out;
          if (!st->started) {
            st->started = true;
            out += SseRetry(1000);
            out += SseEvent("snapshot", hub_.Snapshot(&st->last).dump(), st->last);
            out += SseEvent("tick", hub_.Tick(&st->sent).dump());
            st->next_tick = clock::now() + push;
          } else {
            const auto wait = std::min<clock::duration>(
                std::chrono::milliseconds(250),
                std::max<clock::duration>(st->next_tick - clock::now(), {}));
            bool stale = false;
            const auto events = hub_.WaitEvents(
                st->last, std::chrono::duration_cast<std::chrono::milliseconds>(wait), &stale);
            if (stale) {  // fell behind the bounded log: start over from a snapshot
              st->sent.clear();
              out += SseEvent("snapshot", hub_.Snapshot(&st->last).dump(), st->last);
            }
            out += EventsText(events);
            if (!events.empty()) st->last = events.back().id;
            if (clock::now() >= st->next_tick) {
              out += SseEvent("tick", hub_.Tick(&st->sent).dump());
              st->next_tick = clock::now() + push;
            }
            if (out.empty() && clock::now() - st->last_write > std::chrono::seconds(15)) {
              out = SseComment("keep-alive");
            }
          }
          if (out.empty()) return true;
          st->last_write = clock::now();
          return sink.write(out.data(), out.size());
        });
  });
  server_->set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (res.status == 404) {
      res.set_content("not found: " + req.path + "\n", "text/plain; charset=utf-8");
    }
  });
}

}  // namespace wingman::dashboard
