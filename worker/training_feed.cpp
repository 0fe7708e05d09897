#include "worker/training_feed.h"

#include <time.h>

#include <spdlog/spdlog.h>

#include "worker/env_batch.h"

namespace wingman::worker {

EnvOptions TrainingEnvOptions(const AppConfig& config) {
  return config.randomize.Apply(config.env);
}

std::function<std::unique_ptr<VecEnv>(int, int, uint64_t)> TrainEnvFactory(
    std::shared_ptr<ScenarioFeed> feed) {
  return [feed](int, int num_envs, uint64_t seed) -> std::unique_ptr<VecEnv> {
    return std::make_unique<EnvBatch>(feed, num_envs, seed);
  };
}

nlohmann::json FeedJson(const ScenarioFeed& feed) {
  const FeedStats s = feed.stats();
  return {{"streaming", feed.streaming()}, {"cities", s.cities},   {"scenarios", s.scenarios},
          {"plan_s", s.plan_s},            {"plan_cpu_s", s.plan_cpu_s},
          {"wait_s", s.wait_s},            {"windows", s.windows},
          {"skipped_refreshes", s.skipped}};
}

void LogFeed(uint32_t worker_id, const ScenarioFeed& feed) {
  if (!feed.streaming()) return;
  const FeedStats s = feed.stats();
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  const double process_cpu_s = static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  spdlog::info(
      "worker {} stream: {} cities ({} scenarios), planning {:.1f} s CPU of the process' {:.1f} s "
      "({:.1f}%), {} refreshes skipped (no new city ready), {:.1f} s waited",
      worker_id, s.cities, s.scenarios, s.plan_cpu_s, process_cpu_s,
      process_cpu_s > 0 ? 100.0 * s.plan_cpu_s / process_cpu_s : 0.0, s.skipped, s.wait_s);
}

}  // namespace wingman::worker
