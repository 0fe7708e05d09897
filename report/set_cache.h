// A disk cache of planned evaluation sets (the validation set and the test tiers' parts).
//
// These sets do not depend on what is trained: they are planned from fixed seeds (FM², Ceres,
// then the oracle's avoidability check), which costs minutes on two cores. A set is stored under
// a key that names everything it was made from: the set's name, the scenario and env options as
// YAML, its size, the map files' sizes and modification times, and the build (the size and
// modification time of the binary or shared object holding this code). Reading compares the
// stored key text with the wanted one, so a changed option or a rebuilt binary plans again;
// the scenarios are read back bit for bit (worker/scenario_file.h), so a cached set flies the
// same episodes as a planned one. A file that cannot be read is planned again and replaced.
//
// Where: $WINGMAN_CACHE_DIR, else $XDG_CACHE_HOME/wingman/sets, else ~/.cache/wingman/sets;
// eval.set_cache = false turns it off.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/config.h"
#include "planner/scenario.h"
#include "worker/env_options.h"

namespace wingman::report {

struct CachedSet {
  std::vector<planner::Scenario> scenarios;
  int64_t checked = 0;      // scenarios the avoidability check flew
  int64_t unavoidable = 0;  // of them, left out
};

struct SetCacheStats {
  int64_t hits = 0, misses = 0, write_errors = 0, read_errors = 0;
};

class SetCache {
 public:
  // An empty dir: no cache (every Get plans).
  explicit SetCache(std::filesystem::path dir = {});
  static std::filesystem::path DefaultDir();

  // The set stored under `key`, or make()'s result, which is then stored.
  CachedSet Get(const std::string& key, const std::function<CachedSet()>& make);
  const std::filesystem::path& dir() const { return dir_; }
  const SetCacheStats& stats() const { return stats_; }

 private:
  std::filesystem::path dir_;
  SetCacheStats stats_;
};

// The avoidable ones of `planned` under `env` (worker::KeepAvoidable) with the check's counts,
// logged with `what` naming the set.
CachedSet KeepAvoidableSet(std::vector<planner::Scenario> planned, const worker::EnvOptions& env,
                           const std::string& what);

// What identifies the code that plans and checks a set: a hash of its sources (planner/, worker/,
// the set code of report/), the compiler, its flags and the Ceres and Eigen versions, taken at
// build time (report/hash_sources.cmake).
std::string BuildIdentity();
// A map spec with the size and modification time of the file it names (if it names one), so
// that an edited map file is planned again.
std::string MapKey(const std::string& spec);
// An Options struct as YAML text (all its fields), for a key.
template <class Options>
std::string OptionsText(Options options) {
  return YAML::Dump(EncodeConfig(options));
}

}  // namespace wingman::report
