// The run folders that `wingman report` and `wingman compare` put into one report.
#pragma once

#include <string>
#include <vector>

#include "report/run_data.h"

namespace wingman::report {

// Run folders named by `dirs` (each a run folder or a folder of run folders, sorted by name).
// Throws ConfigError for a path that is neither, or a run folder that cannot be read.
std::vector<RunData> LoadRunFolders(const std::vector<std::string>& dirs);

}  // namespace wingman::report
