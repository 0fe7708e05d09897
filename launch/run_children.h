// The child processes of a `wingman launch` run, as the supervisor starts them: sub-commands of
// the wingman executable, all reading the run's one resolved config.yaml.
//
// - wingman dashboard --config C --run-dir RUN --run-id ID --record RUN --url-file URL_FILE
// - wingman learner (--run-dir | --resume) RUN --run-id ID --config C --linger-s 120
// - wingman worker --id I --run-id ID --config C
//
// with URL_FILE = RUN/dashboard.url. Under --secure the learner and the workers also get
// `--set transport.qos_file=RUN/security/ROLE.xml`, and every child gets
// `--set transport.participant_id=P`, an id of its own (launch/participant_ids.h). Each gets
// SIGTERM should the launcher die (PR_SET_PDEATHSIG), even by SIGKILL: nothing of a run outlives
// its launcher. The learner and the workers get the run key (transport/weights_auth.h) in their
// environment only, never on a command line or in the run folder: the learner signs its weights
// with it and the workers load only weights that verify.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/run_dir.h"
#include "launch/launch_options.h"
#include "launch/supervisor.h"

namespace wingman::launch {

struct RunChildrenOptions {
  std::string executable;         // the wingman executable
  std::filesystem::path run_dir;  // the run folder; logs in its logs/
  std::string config_file;        // the run's resolved config.yaml (absolute)
  std::string run_id;
  uint32_t domain_id = 0;                            // transport.domain_id: for the participant ids
  std::map<std::string, std::string> role_profiles;  // --secure: role -> profile file
  std::string run_key_entry;  // NAME=HEX: the run key in the children's environment
  bool dashboard = true;      // dashboard.launch
  LaunchOptions launch;       // worker_nice, learner_own_session, learner_cpus
  // The CPUs of the workers and the dashboard (empty: the launcher's): with learner_cpus, all but
  // the last learner_cpus of the launcher's set.
  std::vector<int> cpus;
};

// What `wingman launch` starts besides the run folder, its run id and the resolved config.
struct RunChildrenRequest {
  std::string algo;         // train.algo (for the log)
  LaunchOptions launch;     // launch: workers, envs per worker, nice, CPUs
  uint32_t domain_id = 0;   // transport.domain_id
  std::string qos_file;     // transport.qos_file
  bool dashboard = true;    // dashboard.launch
  bool secure = false;      // --secure: every process gets its role's DDS-Security identity
  std::string credentials;  // with secure: a make-credentials folder (empty: made in RUN/credentials)
};

// The wingman executable's learner, workers and dashboard for run `dir`, with the run's
// identities when secure (secure_profiles.h), a fresh run key, and the workers and the dashboard
// off the last launch.learner_cpus CPUs of the caller's set (learner_cpus.h). Logs the run.
RunChildrenOptions PrepareRunChildren(const RunDir& dir, const std::string& run_id,
                                      const RunChildrenRequest& request);

// The factories the supervisor calls; they share one ParticipantIds, so every start (restarts
// too) gets a participant id no earlier start had.
ChildFactory MakeRunChildren(const RunChildrenOptions& options);

// A fresh run key as an environment entry (NAME=HEX), drawn per launch.
std::string NewRunKeyEntry();

// A new run id: NAME-<8 hex digits>.
std::string NewRunId(const std::string& name);

// The run id, which outlives restarts: a resumed run keeps the one in RUN/run_id (workers,
// dashboard: one run); else, or if there is none, a new one named after the folder. Written to
// RUN/run_id.
std::string ResolveRunId(const std::filesystem::path& run_dir, bool resume);

// The CPUs of the workers and the dashboard: all but the last `learner_cpus` of the calling
// thread's set, which the learner's training thread has to itself (launch/learner_cpus.h); empty
// (anywhere) when the set has no more CPUs than that. Logs the split.
std::vector<int> WorkerCpus(uint32_t learner_cpus);

// True once the learner has written `result_file` (learner.json) at or after the moment this
// was made: a file from an earlier launch of the run (--resume) is older. The learner then waits
// (--linger-s) for the workers to stop first.
std::function<bool()> LearnerFinished(const std::filesystem::path& result_file);

// The first line of `url_file` once the dashboard has written it (atomically), else empty.
std::string ReadDashboardUrl(const std::filesystem::path& url_file);

// Once the dashboard has written its URL: logs it and, with `open_browser` and a display, opens
// it with xdg-open (a child that the supervisor reaps). Returns the URL, or empty if not yet.
std::string AnnounceDashboard(const std::filesystem::path& url_file, bool open_browser);

// The supervisor's options from the launch section; `resume`: the first learner resumes the run.
SupervisorOptions SupervisorOptionsOf(const LaunchOptions& launch, bool resume);

// RUN/learner.json, the learner's result; false with the reason if it is missing or unreadable.
bool ReadLearnerResult(const std::filesystem::path& file, nlohmann::json* result, std::string* why);

}  // namespace wingman::launch
