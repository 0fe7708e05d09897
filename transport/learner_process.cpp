#include "transport/learner_process.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

namespace wingman::transport {

LearnerServiceOptions ServiceOptionsOf(const LearnerProcess& p, const std::string& run_id) {
  const AppConfig& config = p.config;
  LearnerServiceOptions o;
  o.run_id = run_id;
  o.max_env_steps = static_cast<uint64_t>(config.train.budget);
  o.max_seconds = config.launch.max_seconds;
  o.metrics_period_s = config.launch.metrics_period_s;
  o.eval_period_s = config.launch.eval_period_s;
  o.target_success = config.launch.target_success;
  o.checkpoint_dir = p.dir.checkpoints_dir().string();
  return o;
}

std::function<void(const nlohmann::json&)> RecordAndLog(const LearnerProcess& p) {
  return [&p](const nlohmann::json& rec) {
    p.metrics.Write(rec);
    p.log(rec);
  };
}

nlohmann::json LearnerResultJson(const AppConfig& config, const LearnerServiceResult& r,
                                 LearnerTransport& transport) {
  return {{"algo", config.train.algo},    {"env_steps", r.env_steps},
          {"updates", r.updates},         {"version", r.version},
          {"episodes", r.episodes},       {"wall_s", r.wall_s},
          {"stop_reason", r.stop_reason}, {"time_to_success_s", r.time_to_success},
          {"final_eval", r.final_eval},   {"transport", InboxJson(transport.inbox())}};
}

void LingerUntilStopped(double seconds, const std::atomic<bool>& stop) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop.load(std::memory_order_relaxed) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void LogLearnerProgress(const nlohmann::json& rec) {
  if (rec["type"] == "eval") {
    spdlog::info("evaluation ({}) at {} env steps: success {:.3f}", rec["kind"].get<std::string>(),
                 rec["env_steps"].get<uint64_t>(), rec["eval"]["success_rate"].get<double>());
    return;
  }
  const auto& inbox = rec["inbox"];
  spdlog::info(
      "t {:.0f} s  env steps {} ({:.0f}/s)  updates {} ({:.0f}/s)  v{}  episodes {}  "
      "train success {:.2f}  workers alive {}  lost {}  rejected {}",
      rec["wall_s"].get<double>(), rec["env_steps"].get<uint64_t>(),
      rec["env_steps_per_s"].get<double>(), rec["updates"].get<uint64_t>(),
      rec["updates_per_s"].get<double>(), rec["version"].get<uint64_t>(),
      rec["episodes"].get<uint64_t>(), rec["train_success_rate"].get<double>(),
      inbox["workers_alive"].get<uint64_t>(), inbox["lost_batches"].get<uint64_t>(),
      inbox["rejected_total"].get<uint64_t>());
}

}  // namespace wingman::transport
