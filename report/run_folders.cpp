#include "report/run_folders.h"

#include <algorithm>
#include <filesystem>

#include "common/config.h"

namespace wingman::report {
namespace {

namespace fs = std::filesystem;

bool IsRunFolder(const fs::path& p) {
  return fs::exists(p / "config.yaml") || fs::exists(p / "metrics.jsonl") || fs::exists(p / "summary.json");
}

}  // namespace

std::vector<RunData> LoadRunFolders(const std::vector<std::string>& dirs) {
  std::vector<RunData> runs;
  for (const std::string& d : dirs) {
    const fs::path p(d);
    std::vector<fs::path> found;
    if (IsRunFolder(p)) {
      found.push_back(p);
    } else if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p)) {
        if (e.is_directory() && IsRunFolder(e.path())) found.push_back(e.path());
      }
      std::sort(found.begin(), found.end());
    }
    if (found.empty()) throw ConfigError("'" + d + "' is not a run folder nor a folder of run folders");
    for (const fs::path& f : found) {
      try {
        runs.push_back(LoadRun(f));
      } catch (const RunFormatError& e) {
        throw ConfigError(e.what());
      }
    }
  }
  return runs;
}

}  // namespace wingman::report
