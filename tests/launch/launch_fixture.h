// What the tests that start the real `wingman launch` share (tests/transport/launch_test.cpp,
// tests/reliability/fault_test.cpp): a run folder per test, the two scenario sets they train on,
// the test config, the launcher's children, its metrics records and its summary.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "transport/process.h"

namespace wingman::launch_testing {

namespace fs = std::filesystem;
using nlohmann::json;

// The small fixture set (ScenarioOptions::Small() with the learning tests' sizes): seconds to
// plan, for the tests of the machinery.
constexpr const char* kSmallSet =
    "seed: 1\n"
    "scenarios: {mode: library, train_per_place: 10, held_out: 30, held_out_map_per_place: 1, "
    "held_out_maps: ['city:seed=1001'], starts_per_setup: 5}\n"
    "eval: {tiers: [], set: held_out, episodes: 30}\n";

// The learning set of the in-process learning tests (ppo_uav_fixture.h: LearningSetConfig): the
// default scenario library on its one training city, 300 training scenarios (100 per place), 200
// held-out starts on the same setups, disjoint from the training starts; no held-out maps.
constexpr const char* kLearningSet =
    "seed: 1\n"
    "scenarios: {mode: library, train_per_place: 100, held_out: 200, held_out_maps: []}\n"
    "env: {observation: sensing}\n"
    "randomize: {master_speed_scale: [1, 1], timing_jitter: 0, sensing_noise: 0, sensing_miss: 0}\n"
    "eval: {tiers: [], set: held_out, episodes: 200}\n";

// `set` (one of the above) with its master seed `seed`.
inline std::string WithSeed(const std::string& set, int seed) {
  const std::string first = "seed: 1\n";
  if (set.rfind(first, 0) != 0) throw std::invalid_argument("WithSeed: the set does not start with " + first);
  return "seed: " + std::to_string(seed) + "\n" + set.substr(first.size());
}

// A fresh, empty folder for one test: TMPDIR/wingman-SUITE-NAME-PID.
inline fs::path TestDir(const std::string& suite, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("wingman-" + suite + "-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// DIR/test.yaml: `set`, the run folder DIR/run, the test's own DDS domain (with
// `transport_extra`, ", key: value" pairs, in the transport section) and `extra` sections.
inline std::string WriteLaunchConfig(const fs::path& dir, uint32_t domain, const std::string& extra,
                                     const std::string& transport_extra = "",
                                     const std::string& set = kSmallSet) {
  const fs::path file = dir / "test.yaml";
  std::ofstream out(file);
  out << set << "run: {dir: '" << dir.string() << "', name: run}\n"
      << "transport: {domain_id: " << domain << transport_extra << "}\n"
      << extra;
  return file.string();
}

// Polls `done` every 50 ms; false after `limit` (a bound against hanging, not a timing test).
inline bool WaitUntil(const std::function<bool()>& done, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

// Waits for child `pid`: its exit code, or 128 + the signal that ended it.
inline int WaitExit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The children of `parent` whose sub-command is `role` ("learner", "worker", "dashboard").
inline std::vector<pid_t> Children(pid_t parent, const std::string& role) {
  std::vector<pid_t> out;
  std::ifstream in("/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) +
                   "/children");
  pid_t pid;
  while (in >> pid) {
    std::ifstream cmd("/proc/" + std::to_string(pid) + "/cmdline");
    std::string arg;
    std::getline(cmd, arg, '\0');  // the executable
    std::getline(cmd, arg, '\0');  // the sub-command
    if (arg == role) out.push_back(pid);
  }
  return out;
}

// The records of a metrics.jsonl with "type" `type` (all when empty); a line still being written
// is skipped.
inline std::vector<json> Records(const fs::path& metrics, const std::string& type = "") {
  std::vector<json> out;
  std::ifstream in(metrics);
  std::string line;
  while (std::getline(in, line)) {
    try {
      json j = json::parse(line);
      if (type.empty() || j.value("type", "") == type) out.push_back(std::move(j));
    } catch (const json::exception&) {
    }
  }
  return out;
}

// The newest learner record (null when there is none yet).
inline json LastLearnerRecord(const fs::path& metrics) {
  auto r = Records(metrics, "learner");
  return r.empty() ? json() : std::move(r.back());
}

// The learner's updates in its newest record (0 before the first).
inline uint64_t LastUpdates(const fs::path& metrics) {
  const json last = LastLearnerRecord(metrics);
  return last.is_null() ? 0 : last["updates"].get<uint64_t>();
}

inline json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// `wingman launch --config CONFIG` to its end (expected: exit 0); the run's summary.json.
inline json RunLaunch(const std::string& program, const fs::path& dir, const std::string& config) {
  const pid_t launch =
      transport::SpawnProcess({program, "launch", "--config", config}, (dir / "launch.out").string());
  EXPECT_EQ(WaitExit(launch), 0) << "see " << (dir / "launch.out");
  json s = ReadJson(dir / "run" / "summary.json");
  std::printf("%s\n", s.dump().c_str());
  return s;
}

}  // namespace wingman::launch_testing
