// The runs of `wingman compare` (report/compare.h) and the child processes that train them:
// planning the jobs (rows x sweep values x seeds, each over DDS or in-process), their command
// lines, and running a child under a wall-clock limit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/app_config.h"
#include "report/compare.h"

namespace wingman::report {

struct CompareJob {
  std::string label, algo, preset_file, preset, sweep_key, sweep_value, transport;
  std::vector<std::string> extra_sets;  // e.g. ppo-lstm's memory, a split run's place
  uint64_t seed = 1;
  std::string name;
};

// This program (/proc/self/exe): the runs are its `launch` and `train` sub-commands.
std::filesystem::path SelfExe();

struct ChildResult {
  int exit_code = 0;       // the exit status, 128 + signal if killed
  bool timed_out = false;  // stopped by compare at the wall-clock limit
};

// SIGINT and SIGTERM of compare stop the running child (RunChild) and then compare itself.
void PassOnInterrupts();

// Runs argv (stdout and stderr to `log`) in its own process group, so that at `limit_s` (0: none)
// the whole run (a launcher and its learner and workers) can be stopped: SIGINT first (the
// launcher then stops its children and writes its summary), SIGKILL to the group 30 s later.
// A Ctrl-C of compare is passed on the same way and then rethrown as an error.
ChildResult RunChild(const std::vector<std::string>& argv, const std::filesystem::path& log,
                     double limit_s = 0);

// Does this build's `wingman <command> [args] --print-config` accept these arguments?
bool Accepts(const std::vector<std::string>& args, const std::filesystem::path& scratch);

// The command line (after the program) that trains `job` into runs/<job.name>.
std::vector<std::string> TrainArgsOf(const CompareJob& job, const AppConfig& c,
                                     const UserConfigArgs& user, const std::filesystem::path& runs);

// The jobs of the comparison. Rows this build cannot run go to *absent, transport choices worth
// saying to *notes.
std::vector<CompareJob> PlanJobs(const AppConfig& c, const UserConfigArgs& user, bool have_launch,
                                 const std::filesystem::path& scratch,
                                 std::vector<std::string>* absent, std::vector<std::string>* notes);

}  // namespace wingman::report
