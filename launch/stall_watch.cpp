#include "launch/stall_watch.h"

#include <fmt/format.h>

#include <stdexcept>

namespace wingman::launch {

bool StallWatchOptions::IsValid(std::string* why) const {
  if (!(unheard_after_s > 0 && record_fresh_s > 0)) {
    if (why) {
      *why = fmt::format("unheard_after_s and record_fresh_s must be > 0, got {} and {}",
                         unheard_after_s, record_fresh_s);
    }
    return false;
  }
  return true;
}

StallWatch::StallWatch(StallWatchOptions options) : options_(options) {
  if (std::string why; !options_.IsValid(&why)) throw std::invalid_argument("StallWatch: " + why);
}

std::vector<StallVerdict> StallWatch::Check(
    const nlohmann::json& record, const std::map<uint32_t, Supervisor::RunningWorker>& running,
    double now_s) {
  std::vector<StallVerdict> out;
  if (!record.is_object() || !record.contains("inbox")) return out;
  const double wall_s = record.value("wall_s", 0.0);
  if (wall_s != record_wall_s_) {
    record_wall_s_ = wall_s;
    record_seen_s_ = now_s;
  }
  if (now_s - record_seen_s_ > options_.record_fresh_s) return out;
  const nlohmann::json& workers = record["inbox"].value("workers", nlohmann::json::array());
  for (const nlohmann::json& w : workers) {
    if (w.value("state", "") != "stalled") continue;
    const auto it = running.find(w.value("id", 0u));
    if (it == running.end()) continue;  // dead (restarted by the supervisor) or given up
    const Supervisor::RunningWorker& process = it->second;
    if (acted_.count(process.pid)) continue;
    const pid_t reported = static_cast<pid_t>(w.value("pid", uint64_t{0}));
    std::string reason;
    if (reported == process.pid) {
      reason = fmt::format(
          "the learner reports it stalled: no transitions or segments for {:.0f} s, last "
          "heartbeat {:.0f} s ago",
          w.value("data_age_s", 0.0), w.value("heartbeat_age_s", 0.0));
    } else if (now_s - process.started_s > options_.unheard_after_s) {
      reason = fmt::format(
          "the learner has not heard of it in the {:.0f} s since its start and still reports the "
          "process it replaced (pid {}) stalled",
          now_s - process.started_s, reported);
    } else {
      continue;
    }
    acted_.insert(process.pid);
    out.push_back({it->first, std::move(reason)});
  }
  return out;
}

}  // namespace wingman::launch
