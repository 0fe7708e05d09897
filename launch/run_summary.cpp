#include "launch/run_summary.h"

namespace wingman::launch {

nlohmann::json MakeRunSummary(const RunFacts& facts, const Summary& supervised,
                              nlohmann::json learner_json) {
  nlohmann::json& transport = learner_json["transport"];
  return {{"algo", facts.algo},
          {"workers", facts.workers},
          {"envs_per_worker", facts.envs_per_worker},
          {"env_steps", learner_json["env_steps"]},
          {"updates", learner_json["updates"]},
          {"episodes", learner_json["episodes"]},
          {"wall_s", facts.wall_s},
          {"learner_wall_s", learner_json["wall_s"]},
          {"stop_reason", facts.stopped_by_signal ? std::string("signal")
                                                  : learner_json["stop_reason"].get<std::string>()},
          {"time_to_success_s", learner_json["time_to_success_s"]},
          {"final_eval", learner_json["final_eval"]},
          {"worker_restarts", supervised.worker_restarts},
          {"stall_restarts", supervised.stall_restarts},
          {"learner_restarts", supervised.learner_restarts},
          {"secure", facts.secure},
          {"lost_batches", transport["lost_batches"]},
          {"times_stalled", transport["times_stalled"]},
          {"rejected", transport["rejected"]},
          {"foreign_run", transport["foreign_run"]},
          {"impersonation", transport["impersonation"]},
          {"shm_cleaned", supervised.shm_cleaned},
          {"run_id", facts.run_id}};
}

}  // namespace wingman::launch
