#include "transport/actor_reports.h"

#include <unistd.h>

#include <stdexcept>

#include "transport/worker_loop.h"

namespace wingman::transport {

namespace {

double WallTime() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

StepRate::StepRate(double period_s, Clock::time_point now)
    : period_s_(period_s), older_{now, 0}, newer_{now, 0} {}

double StepRate::At(Clock::time_point now, uint64_t steps) {
  if (std::chrono::duration<double>(now - newer_.at).count() >= period_s_) {
    older_ = newer_;
    newer_ = {now, steps};
  }
  const double span = std::chrono::duration<double>(now - older_.at).count();
  return span > 0 && steps >= older_.steps ? static_cast<double>(steps - older_.steps) / span : 0.0;
}

std::vector<float> DownsamplePath(const std::vector<float>& path, uint32_t max_points) {
  const size_t n = path.size() / 3;
  if (n <= max_points || max_points < 2) return path;
  std::vector<float> out;
  out.reserve(3 * max_points);
  for (uint32_t k = 0; k < max_points; ++k) {
    const size_t i = (k * (n - 1)) / (max_points - 1);  // k = last -> i = n - 1
    out.insert(out.end(), path.begin() + 3 * i, path.begin() + 3 * i + 3);
  }
  return out;
}

ActorReports::ActorReports(const ActorIdentity& id, std::span<const char* const> outcome_names,
                           WorkerTransport& transport)
    : id_(id),
      outcome_names_(outcome_names),
      transport_(transport),
      rate_(id.heartbeat_s, Clock::now()),
      last_status_(Clock::now()) {}

void ActorReports::Status(WorkerLoopStats& s) {
  const auto now = Clock::now();
  WorkerStatusMessage st;
  st.run_id = id_.run_id;
  st.worker_id = id_.worker_id;
  st.incarnation = id_.incarnation;
  st.pid = static_cast<uint64_t>(::getpid());
  st.wall_time = WallTime();
  st.env_steps = s.env_steps;
  st.episodes = s.episodes;
  st.policy_version = s.policy_version;
  st.env_steps_per_s = rate_.At(now, s.env_steps);
  st.samples_sent = s.batches_sent;
  st.publish_failures = s.publish_failures;
  st.weights_rejected =
      s.weights_rejected + transport_.foreign_weights() + transport_.refused_weights();
  if (!transport_.PublishStatus(st)) ++s.publish_failures;
  last_status_ = now;
}

bool ActorReports::StatusIfDue(WorkerLoopStats& s) {
  if (std::chrono::duration<double>(Clock::now() - last_status_).count() < id_.heartbeat_s) {
    return false;
  }
  Status(s);
  return true;
}

void ActorReports::Episode(EpisodeEnd& end, uint64_t policy_version, WorkerLoopStats& s) {
  if (end.outcome < 0 || static_cast<size_t>(end.outcome) >= outcome_names_.size()) {
    throw std::out_of_range("episode outcome " + std::to_string(end.outcome) +
                            ": the environment names " + std::to_string(outcome_names_.size()) +
                            " outcome codes");
  }
  ++s.episodes;
  EpisodeSummaryMessage m;
  m.run_id = id_.run_id;
  m.worker_id = id_.worker_id;
  m.policy_version = policy_version;
  m.env_steps = s.env_steps;
  m.scenario = std::move(end.scenario);
  m.outcome = outcome_names_[end.outcome];
  m.episode_return = end.episode_return;
  m.length = end.length;
  m.min_separation = end.min_separation;
  m.path = DownsamplePath(end.path, id_.path_points);
  m.planned_path = DownsamplePath(end.planned_path, id_.path_points);
  m.master_path = DownsamplePath(end.master_path, id_.path_points);
  if (!transport_.PublishEpisode(m)) ++s.publish_failures;
}

}  // namespace wingman::transport
