#include "dashboard/run_folder.h"

#include "common/metrics_record.h"
#include "common/run_record.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <chrono>
#include <fstream>
#include <stdexcept>

namespace wingman::dashboard {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <class T>
T Get(const json& line, std::initializer_list<const char*> keys, T fallback) {
  for (const char* key : keys) {
    const auto it = line.find(key);
    if (it == line.end() || it->is_null()) continue;
    try {
      return it->get<T>();
    } catch (const json::exception&) {
      throw std::invalid_argument(std::string("field '") + key + "' has the wrong type: " +
                                  it->dump());
    }
  }
  return fallback;
}

// A path field ("path", "planned_path", "master_path"): [[x, y, z], ...] or flat [x, y, z, ...].
std::vector<float> PathFromJson(const json& path, const std::string& field) {
  std::vector<float> out;
  if (path.is_null()) return out;
  if (!path.is_array()) throw std::invalid_argument("field '" + field + "' must be a list, got " + path.dump());
  for (const auto& item : path) {
    if (item.is_array()) {
      if (item.size() != 3) {
        throw std::invalid_argument("a point of '" + field + "' must be [x, y, z], got " + item.dump());
      }
      for (const auto& v : item) out.push_back(v.get<float>());
    } else if (item.is_number()) {
      out.push_back(item.get<float>());
    } else {
      throw std::invalid_argument("field '" + field + "' holds a non-number: " + item.dump());
    }
  }
  if (out.size() % 3 != 0) {
    throw std::invalid_argument("field '" + field + "' must hold [n, 3] numbers, got " +
                                std::to_string(out.size()));
  }
  return out;
}

bool IsAxis(const std::string& key) {
  static const char* kAxes[] = {"env_steps", "updates", "version", "wall_time", "wall_s", "kind",
                                "type", "run_id", "time", "step"};
  return std::any_of(std::begin(kAxes), std::end(kAxes), [&](const char* a) { return key == a; });
}

void Flatten(const json& obj, const std::string& prefix, bool top, LearnerMetricsMessage* m);

// The learner's per-worker table ("inbox": {"workers": [{"id": 3, "lost_batches": 0, ...}]})
// becomes "worker.<id>.<field>", the names RunModel reads per worker.
void FlattenWorkers(const json& workers, LearnerMetricsMessage* m) {
  for (const auto& w : workers) {
    if (!w.is_object()) continue;
    auto id = w.find("id");
    if (id == w.end()) id = w.find("worker_id");
    if (id == w.end() || !id->is_number_unsigned()) continue;
    json fields = w;
    fields.erase("id");
    fields.erase("worker_id");
    Flatten(fields, "worker." + std::to_string(id->get<uint64_t>()) + ".", false, m);
  }
}

// Numbers (and booleans) become metrics named by their path. At the top level the axes are
// skipped; the trainer's own metrics ("train": {"loss": ...}) keep their plain names, as over
// DDS; an "eval" record's figures ("eval": {...}) are "eval.<name>", not "eval.eval.<name>".
void Flatten(const json& obj, const std::string& prefix, bool top, LearnerMetricsMessage* m) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& key = it.key();
    if (top && IsAxis(key)) continue;
    if (key == "workers" && it->is_array()) {
      FlattenWorkers(*it, m);
    } else if (it->is_number()) {
      m->names.push_back(prefix + key);
      m->values.push_back(it->get<double>());
    } else if (it->is_boolean()) {
      m->names.push_back(prefix + key);
      m->values.push_back(it->get<bool>() ? 1.0 : 0.0);
    } else if (it->is_object()) {
      const bool plain = top && (key == "train" || prefix == key + ".");
      Flatten(*it, plain ? prefix : prefix + key + ".", false, m);
    }
  }
}

}  // namespace

EpisodeSummaryMessage EpisodeFromJson(const json& line, const std::string& run_id) {
  EpisodeSummaryMessage e;
  e.run_id = run_id;
  e.worker_id = Get<uint32_t>(line, {"worker_id", "worker"}, 0);
  e.policy_version = Get<uint64_t>(line, {"policy_version"}, 0);
  e.env_steps = Get<uint64_t>(line, {"env_steps"}, 0);
  e.scenario = Get<std::string>(line, {"scenario"}, "");
  e.outcome = Get<std::string>(line, {"outcome"}, "");
  if (e.outcome.empty()) throw std::invalid_argument("episode line without an 'outcome'");
  e.episode_return = Get<float>(line, {"return", "episode_return"}, 0.0f);
  e.length = Get<uint32_t>(line, {"length"}, 0);
  e.min_separation = Get<float>(line, {"min_separation"}, 0.0f);
  if (const auto it = line.find("path"); it != line.end()) e.path = PathFromJson(*it, "path");
  if (const auto it = line.find("planned_path"); it != line.end()) {
    e.planned_path = PathFromJson(*it, "planned_path");
  }
  if (const auto it = line.find("master_path"); it != line.end()) {
    e.master_path = PathFromJson(*it, "master_path");
  }
  return e;
}

WorkerStatusMessage WorkerStatusFromJson(const json& line, const std::string& run_id) {
  WorkerStatusMessage s;
  s.run_id = run_id;
  if (!line.contains("worker_id") && !line.contains("worker")) {
    throw std::invalid_argument("worker_status line without a 'worker_id'");
  }
  s.worker_id = Get<uint32_t>(line, {"worker_id", "worker"}, 0);
  s.incarnation = Get<uint64_t>(line, {"incarnation"}, 0);
  s.pid = Get<uint64_t>(line, {"pid"}, 0);
  s.wall_time = Get<double>(line, {"wall_time"}, 0.0);
  s.env_steps = Get<uint64_t>(line, {"env_steps"}, 0);
  s.episodes = Get<uint64_t>(line, {"episodes"}, 0);
  s.policy_version = Get<uint64_t>(line, {"policy_version"}, 0);
  s.env_steps_per_s = Get<double>(line, {"env_steps_per_s"}, 0.0);
  s.samples_sent = Get<uint64_t>(line, {"samples_sent"}, 0);
  s.publish_failures = Get<uint64_t>(line, {"publish_failures"}, 0);
  s.weights_rejected = Get<uint64_t>(line, {"weights_rejected"}, 0);
  return s;
}

std::optional<LearnerMetricsMessage> LearnerMetricsFromJson(const json& line,
                                                            const std::string& run_id,
                                                            double start_time) {
  LearnerMetricsMessage m;
  m.run_id = run_id;
  m.env_steps = Get<uint64_t>(line, {"env_steps"}, 0);
  m.updates = Get<uint64_t>(line, {"updates"}, 0);
  m.version = Get<uint64_t>(line, {"version"}, 0);
  m.wall_time = Get<double>(line, {"wall_time"}, 0.0);
  if (m.wall_time == 0 && line.contains("wall_s")) {
    m.wall_time = start_time + Get<double>(line, {"wall_s"}, 0.0);  // seconds since the start
  }
  const std::string kind = RecordKind(line);
  // Evaluations and other non-training records keep their kind as a name prefix.
  const std::string prefix = kind == kLearnerRecord || kind == "record" ? "" : kind + ".";
  Flatten(line, prefix, true, &m);
  if (m.names.empty()) return std::nullopt;
  return m;
}

json ToJson(const EpisodeSummaryMessage& e, double wall_time) {
  return {{"type", "episode"},
          {"worker_id", e.worker_id},
          {"policy_version", e.policy_version},
          {"env_steps", e.env_steps},
          {"scenario", e.scenario},
          {"outcome", e.outcome},
          {"return", e.episode_return},
          {"length", e.length},
          {"min_separation", e.min_separation},
          {"path", e.path},
          {"planned_path", e.planned_path},
          {"master_path", e.master_path},
          {"wall_time", wall_time}};
}

namespace {
void AppendFloat(std::string* out, float v) {
  if (std::isfinite(v)) {
    fmt::format_to(std::back_inserter(*out), "{}", v);
  } else {
    out->append("null");
  }
}
void AppendFloats(std::string* out, const char* key, const std::vector<float>& values) {
  out->append(",\"").append(key).append("\":[");
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) out->push_back(',');
    AppendFloat(out, values[i]);
  }
  out->push_back(']');
}
}  // namespace

std::string EpisodeLine(const EpisodeSummaryMessage& e, double wall_time) {
  std::string out;
  out.reserve(64 + 12 * (e.path.size() + e.planned_path.size() + e.master_path.size()));
  fmt::format_to(std::back_inserter(out),
                 "{{\"type\":\"episode\",\"worker_id\":{},\"policy_version\":{},\"env_steps\":{},"
                 "\"scenario\":{},\"outcome\":{},\"return\":",
                 e.worker_id, e.policy_version, e.env_steps,
                 json(e.scenario).dump(-1, ' ', false, json::error_handler_t::replace),
                 json(e.outcome).dump(-1, ' ', false, json::error_handler_t::replace));
  AppendFloat(&out, e.episode_return);
  fmt::format_to(std::back_inserter(out), ",\"length\":{},\"min_separation\":", e.length);
  AppendFloat(&out, e.min_separation);
  AppendFloats(&out, "path", e.path);
  AppendFloats(&out, "planned_path", e.planned_path);
  AppendFloats(&out, "master_path", e.master_path);
  out.append(",\"wall_time\":");
  if (std::isfinite(wall_time)) {
    fmt::format_to(std::back_inserter(out), "{}", wall_time);
  } else {
    out.append("null");
  }
  out.push_back('}');
  return out;
}

LineKind ApplyLine(const json& line, const std::string& run_id, Hub& hub, double start_time) {
  if (!line.is_object()) throw std::invalid_argument("a line must be a JSON object");
  const std::string kind = RecordKind(line);
  if (kind == "episode") {
    const auto wall = line.contains("wall_time") ? std::optional<double>(Get<double>(line, {"wall_time"}, 0))
                                                 : std::nullopt;
    hub.OnEpisode(EpisodeFromJson(line, run_id), wall, Source::kFolder);
    return LineKind::kEpisode;
  }
  if (kind == "worker_status") {
    hub.OnWorkerStatus(WorkerStatusFromJson(line, run_id), Source::kFolder);
    return LineKind::kWorkerStatus;
  }
  if (auto m = LearnerMetricsFromJson(line, run_id, start_time)) {
    hub.OnLearnerMetrics(*m, Source::kFolder);
    return LineKind::kLearner;
  }
  return LineKind::kIgnored;
}

std::vector<fs::path> FindRunFolders(const fs::path& dir) {
  auto is_run = [](const fs::path& d) {
    return fs::exists(d / "metrics.jsonl") || fs::exists(d / "episodes.jsonl") ||
           fs::exists(d / "config.yaml");
  };
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::invalid_argument("run folder '" + dir.string() + "' is not a folder");
  }
  if (is_run(dir)) return {dir};
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_directory() && is_run(entry.path())) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

RunFolderTail::RunFolderTail(fs::path dir, std::string run_id)
    : dir_(std::move(dir)), run_id_(std::move(run_id)) {
  for (const char* name : {"metrics.jsonl", "episodes.jsonl", "workers.jsonl"}) {
    File file;
    file.path = dir_ / name;
    files_.push_back(std::move(file));
  }
}

size_t RunFolderTail::PollFile(File& file, Hub& hub) {
  std::error_code ec;
  const auto size = fs::file_size(file.path, ec);
  if (ec) return 0;          // not written (yet)
  if (size < file.offset) {  // truncated or replaced: read it again from the start
    file.offset = 0;
    file.partial.clear();
  }
  if (size == file.offset) return 0;
  std::ifstream in(file.path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(file.offset));
  std::string chunk(size - file.offset, '\0');
  in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  chunk.resize(static_cast<size_t>(in.gcount()));
  file.offset += chunk.size();
  file.partial += chunk;
  size_t applied = 0, start = 0;
  while (true) {
    const size_t end = file.partial.find('\n', start);
    if (end == std::string::npos) break;
    const std::string_view text(file.partial.data() + start, end - start);
    start = end + 1;
    if (text.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    try {
      ApplyLine(json::parse(text), run_id_, hub, start_time_);
      ++applied;
    } catch (const std::exception& e) {  // json::parse_error or a bad field
      ++bad_lines_;
      last_error_ = file.path.filename().string() + ": " + e.what();
      if (bad_lines_ <= 5) spdlog::warn("dashboard: run '{}': skipped a line: {}", run_id_, last_error_);
    }
  }
  file.partial.erase(0, start);
  return applied;
}

// summary.json is written whole (atomically), first without the test tiers, then again with them.
void RunFolderTail::PollSummary(Hub& hub) {
  std::error_code ec;
  const fs::path file = dir_ / "summary.json";
  const auto mtime = fs::last_write_time(file, ec);
  if (ec || (summary_mtime_ && *summary_mtime_ == mtime)) return;
  summary_mtime_ = mtime;
  try {
    std::ifstream in(file);
    const json summary = json::parse(in);
    if (summary.is_object() && summary.contains("test_tiers")) {
      hub.SetTestTiers(run_id_, summary["test_tiers"]);
    }
  } catch (const std::exception& e) {
    ++bad_lines_;
    last_error_ = std::string("summary.json: ") + e.what();
    spdlog::warn("dashboard: run '{}': {}", run_id_, last_error_);
  }
}

size_t RunFolderTail::Poll(Hub& hub) {
  std::error_code ec;
  if (!start_time_) {
    // The learner writes times in seconds since its start; the run started when it wrote its
    // config.yaml (the first file of a run folder).
    const auto t = fs::last_write_time(dir_ / "config.yaml", ec);
    if (!ec) {
      start_time_ = std::chrono::duration<double>(
                        std::chrono::file_clock::to_sys(t).time_since_epoch()).count();
    }
    ec.clear();
  }
  const bool live = !fs::exists(dir_ / "summary.json", ec);
  size_t applied = 0;
  const fs::path world = dir_ / "world.json";
  const auto mtime = fs::last_write_time(world, ec);
  if (!ec && (!world_mtime_ || *world_mtime_ != mtime)) {
    world_mtime_ = mtime;
    try {
      std::ifstream in(world);
      hub.SetWorld(run_id_, WorldFromJson(json::parse(in)));
      ++applied;
    } catch (const std::exception& e) {
      ++bad_lines_;
      last_error_ = std::string("world.json: ") + e.what();
      spdlog::warn("dashboard: run '{}': {}", run_id_, last_error_);
    }
  }
  // A finished run is marked before its lines are read, so its workers show "ended", not "lost".
  if (!live && live_ != false) hub.SetLive(run_id_, false), live_ = false;
  for (auto& file : files_) applied += PollFile(file, hub);
  if (live && live_ != true) hub.SetLive(run_id_, true), live_ = true;
  if (!live) PollSummary(hub);
  return applied;
}

RunFolderWatcher::RunFolderWatcher(std::vector<fs::path> paths, Hub& hub, double poll_s,
                                   std::string run_id, WorldLoader world_loader)
    : paths_(std::move(paths)),
      hub_(hub),
      poll_s_(poll_s),
      run_id_(std::move(run_id)),
      world_loader_(std::move(world_loader)) {
  for (auto& p : paths_) {
    p = p.lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "runs/x/" names the run "x"
    FindRunFolders(p);  // throws now for a path that is not a folder
  }
  PollOnce();
  thread_ = std::thread([this] {
    while (true) {
      {
        std::unique_lock lock(stop_mutex_);
        if (stop_cv_.wait_for(lock, std::chrono::duration<double>(poll_s_), [this] { return stop_; })) {
          return;
        }
      }
      try {
        PollOnce();
      } catch (const std::exception& e) {
        spdlog::warn("dashboard: reading run folders: {}", e.what());
      }
    }
  });
}

RunFolderWatcher::~RunFolderWatcher() {
  {
    std::lock_guard lock(stop_mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RunFolderWatcher::PollOnce() {
  std::lock_guard lock(mutex_);
  for (const auto& p : paths_) {
    std::error_code ec;
    if (!fs::is_directory(p, ec)) continue;
    for (const auto& dir : FindRunFolders(p)) {
      auto& tail = tails_[dir];
      if (!tail) {
        const bool named = !run_id_.empty() && paths_.size() == 1 && dir == paths_[0];
        tail = std::make_unique<RunFolderTail>(dir, named ? run_id_ : dir.filename().string());
        hub_.AddFolderRun(tail->run_id());
        if (world_loader_ && !fs::exists(dir / "world.json")) {
          try {
            if (auto world = world_loader_(dir)) hub_.SetWorld(tail->run_id(), std::move(*world));
          } catch (const std::exception& e) {
            spdlog::warn("dashboard: no map for run '{}': {}", tail->run_id(), e.what());
          }
        }
      }
    }
  }
  for (auto& [dir, tail] : tails_) tail->Poll(hub_);
}

size_t RunFolderWatcher::runs() const {
  std::lock_guard lock(mutex_);
  return tails_.size();
}

}  // namespace wingman::dashboard
