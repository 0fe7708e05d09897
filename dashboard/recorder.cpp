#include "dashboard/recorder.h"

#include "dashboard/run_folder.h"

namespace wingman::dashboard {

RunRecorder::RunRecorder(const std::filesystem::path& dir, std::string run_id,
                         double status_period_s)
    : run_id_(std::move(run_id)),
      status_period_s_(status_period_s),
      episodes_(dir / "episodes.jsonl"),
      workers_(dir / "workers.jsonl") {}

void RunRecorder::OnEpisode(const EpisodeSummaryMessage& e, double wall_time) {
  if (!run_id_.empty() && e.run_id != run_id_) return;
  episodes_.WriteLine(EpisodeLine(e, wall_time));
}

void RunRecorder::OnWorkerStatus(const WorkerStatusMessage& s, double wall_time) {
  if (!run_id_.empty() && s.run_id != run_id_) return;
  {
    std::lock_guard lock(mutex_);
    auto [it, fresh] = last_status_.try_emplace(s.worker_id, wall_time);
    if (!fresh) {
      if (wall_time - it->second < status_period_s_) return;
      it->second = wall_time;
    }
  }
  workers_.Write({{"type", "worker_status"},
                  {"worker_id", s.worker_id},
                  {"incarnation", s.incarnation},
                  {"pid", s.pid},
                  {"wall_time", s.wall_time > 0 ? s.wall_time : wall_time},
                  {"env_steps", s.env_steps},
                  {"episodes", s.episodes},
                  {"policy_version", s.policy_version},
                  {"env_steps_per_s", s.env_steps_per_s},
                  {"samples_sent", s.samples_sent},
                  {"publish_failures", s.publish_failures},
                  {"weights_rejected", s.weights_rejected}});
}

}  // namespace wingman::dashboard
