#include "report/set_cache.h"

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/run_dir.h"
#include "set_code_hash.h"
#include "worker/oracle.h"
#include "worker/scenario_file.h"

namespace wingman::report {

namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bits: names the file; the full key text inside it decides a hit.
uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string FileStamp(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return path + " (missing)";
  return path + " " + std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." +
         std::to_string(st.st_mtim.tv_nsec);
}

}  // namespace

SetCache::SetCache(fs::path dir) : dir_(std::move(dir)) {}

fs::path SetCache::DefaultDir() {
  if (const char* d = std::getenv("WINGMAN_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "wingman" / "sets";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "wingman" / "sets";
  return {};
}

CachedSet SetCache::Get(const std::string& key, const std::function<CachedSet()>& make) {
  if (dir_.empty()) return make();
  char name[32];
  std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(Fnv1a(key)));
  const fs::path meta = dir_ / (std::string(name) + ".json"), data = dir_ / (std::string(name) + ".wsc");
  std::error_code ec;
  if (fs::exists(meta, ec) && fs::exists(data, ec)) {
    try {
      std::ifstream in(meta);
      const nlohmann::json j = nlohmann::json::parse(in);
      if (j.at("key").get<std::string>() == key) {
        CachedSet s;
        s.scenarios = worker::ReadScenarioFile(data.string());
        s.checked = j.at("checked").get<int64_t>();
        s.unavoidable = j.at("unavoidable").get<int64_t>();
        if (static_cast<int64_t>(s.scenarios.size()) != j.at("scenarios").get<int64_t>()) {
          throw std::runtime_error("holds " + std::to_string(s.scenarios.size()) + " scenarios, its index says " +
                                   j.at("scenarios").dump());
        }
        ++stats_.hits;
        return s;
      }
    } catch (const std::exception& e) {
      ++stats_.read_errors;
      spdlog::warn("set cache: {} not used, planned again: {}", data.string(), e.what());
    }
  }
  ++stats_.misses;
  CachedSet s = make();
  try {
    fs::create_directories(dir_);
    // The data first, then the index that makes it visible; both replaced atomically, so that a
    // process reading at the same time sees the old pair or the new one.
    std::ostringstream out;
    worker::WriteScenarios(s.scenarios, out);
    WriteFileAtomic(data, out.str());
    const nlohmann::json j = {{"key", key},
                              {"checked", s.checked},
                              {"unavoidable", s.unavoidable},
                              {"scenarios", s.scenarios.size()}};
    WriteFileAtomic(meta, j.dump(1) + "\n");
  } catch (const std::exception& e) {
    ++stats_.write_errors;
    spdlog::warn("set cache: could not store {} in {}: {}", name, dir_.string(), e.what());
  }
  return s;
}

CachedSet KeepAvoidableSet(std::vector<planner::Scenario> planned, const worker::EnvOptions& env,
                           const std::string& what) {
  worker::AvoidableSummary check;
  CachedSet c;
  c.scenarios = worker::KeepAvoidable(std::move(planned), env, &check);
  c.checked = check.checked;
  c.unavoidable = check.rejected;
  spdlog::info("{}: {} of {} planned scenarios avoidable ({:.1f} s to check)", what, check.checked - check.rejected,
               check.checked, check.seconds);
  return c;
}

std::string BuildIdentity() { return std::string("code ") + WINGMAN_SET_CODE_HASH; }

std::string MapKey(const std::string& spec) {
  const size_t colon = spec.find(':');
  if (colon == std::string::npos) return spec;
  std::string path = spec.substr(colon + 1);
  const size_t comma = path.find(',');
  if (comma != std::string::npos) path = path.substr(0, comma);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return spec;
  return spec + " [" + FileStamp(path) + "]";
}

}  // namespace wingman::report
