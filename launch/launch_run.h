// `wingman launch`'s job: the run folder (new, or the one resumed), its resolved config.yaml
// that every process reads, the learner, the workers and the dashboard as supervised children
// (launch/supervisor.h) until a stop, the learner's budget or its target success rate; then the
// test tiers (flown while the dashboard still shows the run) and RUN/summary.json.
// wingman_launch_run: it flies the tiers with the report library.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <string>

#include "common/app_config.h"

namespace wingman::launch {

struct LaunchRequest {
  AppConfig config;         // resolved; with a resume, from the run folder's config.yaml
  std::string resume;       // the run folder continued (run id, checkpoints); empty: a new run
  bool secure = false;      // DDS-Security identities (launch/secure_profiles.h)
  std::string credentials;  // with `secure`: a make-credentials folder (empty: made in the run)
  const std::atomic<bool>* stop = nullptr;  // set by the caller's signal handler
};

struct LaunchSummary {
  std::filesystem::path run_dir;
  bool learner_result = false;  // the learner wrote RUN/learner.json (else no summary)
  nlohmann::json summary;       // RUN/summary.json
};

// The run folder: the resumed one, else run.dir/run.name (a new name when run.name is empty).
std::filesystem::path LaunchRunDir(const AppConfig& config, const std::string& resume);

// Runs the launch. Throws ConfigError when transport.kind is not dds.
LaunchSummary RunLaunch(const LaunchRequest& request);

}  // namespace wingman::launch
