// `wingman compare`: runs every algorithm x seed (x sweep value), each a child process of this
// program: over DDS (`wingman launch`) where that command exists and the algorithm runs on it,
// else in-process (`wingman train --transport inproc`); the report says which. Resumes: a run
// whose eval/held-out.json exists is skipped, one with a summary.json is only evaluated. Each run
// is then evaluated on the held-out starts (report/evaluation.h) and the report is written
// (report/report.h). A preset (a config file, or the name of one in deploy/presets/) is an extra
// row: its own algorithm and settings, labelled by the file's stem, with the same seeds and
// budget.
// Every run has a wall-clock limit (compare.run_timeout_s); a run stopped by it is evaluated from
// its newest checkpoint and marked timed out in compare.json, and the report keeps it apart.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/app_config.h"
#include "report/report.h"

namespace wingman::report {

// The user's --config and --set, given to every run (a preset's file replaces --config).
struct UserConfigArgs {
  std::string file;
  std::vector<std::string> sets;
};

struct CompareRequest {
  AppConfig config;          // compare's own resolved config (compare.*, report.*)
  UserConfigArgs user;       // the user's --config and --set
  std::string command_line;  // the command line shown in the report
};

struct CompareSummary {
  std::filesystem::path index;  // OUT/index.html
  ReportResult report;
};

// Checks the request, trains and evaluates every run (skipping what is done already) and writes
// the report into config.report.out. Throws ConfigError on bad input, std::runtime_error when a
// run fails or compare is interrupted (SIGINT/SIGTERM are passed on to the running child).
CompareSummary RunCompare(const CompareRequest& request);

// A --preset: a file as given, else a name of deploy/presets/NAME.yaml (ConfigError: neither).
std::string PresetFile(const std::string& preset);

// The non-empty items of `s` separated by `sep`.
std::vector<std::string> SplitList(const std::string& s, char sep);

}  // namespace wingman::report
