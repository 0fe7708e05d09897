// Where an environment batch gets its training scenarios: a fixed, prepared set, or a stream of
// fresh cities planned by a background thread while the environments fly the ones already
// planned (planner/scenario_stream.h; the planning function is given, so this library does not
// depend on the planner's code).
//
// Window k of a stream holds the scenarios of its cities max(0, k - window + 1) .. k, prepared
// (EnvScenarios). An EnvBatch that follows the feed takes window k + 1 after every
// refresh_steps env steps; its environments move to it at their next reset. The planner works
// up to two windows ahead. When planning is slower than flying, a batch either waits for window
// k + 1 (wait = true: the wait is counted, and the run depends only on the seed) or keeps flying
// the newest window that is ready (wait = false, scenarios.stream_wait: training never waits for
// the planner, and which window a batch flies depends on the planner's speed).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "planner/scenario.h"
#include "worker/prepared_scenario.h"

namespace wingman::worker {

struct FeedStats {
  uint64_t cities = 0;       // cities planned
  uint64_t scenarios = 0;    // scenarios planned
  double plan_s = 0;         // seconds spent planning and preparing (the background thread)
  double plan_cpu_s = 0;     // CPU seconds of that: what planning took from the process
  double wait_s = 0;         // seconds the environment batches waited for a window
  uint64_t windows = 0;      // windows handed out
  uint64_t skipped = 0;      // refresh points where no new window was ready (wait = false)
};

class ScenarioFeed {
 public:
  using PlanCity = std::function<std::vector<planner::Scenario>(uint64_t index)>;

  // A fixed set: every window is `set`; refresh_steps() is 0.
  explicit ScenarioFeed(std::shared_ptr<const EnvScenarios> set);
  // A stream: city k = plan(k); windows of `window` cities; a new one every refresh_steps.
  // Plans window 0 before it returns (exceptions from plan pass through).
  ScenarioFeed(PlanCity plan, EnvOptions env, int window, int64_t refresh_steps, bool wait = true);
  ~ScenarioFeed();
  ScenarioFeed(const ScenarioFeed&) = delete;
  ScenarioFeed& operator=(const ScenarioFeed&) = delete;

  // Window k (blocks until it is planned); rethrows a planning error.
  std::shared_ptr<const EnvScenarios> Window(uint64_t k);
  // The newest planned window at or after k, without waiting (null when none is ready yet; the
  // planner is asked for k either way), and its index in *index.
  std::shared_ptr<const EnvScenarios> Newest(uint64_t k, uint64_t* index);
  int64_t refresh_steps() const { return refresh_steps_; }
  bool wait() const { return wait_; }
  bool streaming() const { return static_cast<bool>(state_); }
  FeedStats stats() const;

 private:
  // What the planning thread uses, shared with it: the destructor does not wait for a city being
  // planned (seconds on a large map), it asks the thread to stop and lets it finish alone.
  struct State {
    PlanCity plan;
    EnvOptions env;
    int window = 1;
    std::mutex mutex;
    std::condition_variable changed;
    std::map<uint64_t, std::shared_ptr<const EnvScenarios>> windows;  // the newest few
    std::deque<std::pair<uint64_t, std::vector<planner::Scenario>>> cities;  // the last `window`
    uint64_t wanted = 0;  // the highest window asked for
    std::exception_ptr error;
    bool stop = false;
    FeedStats stats;
    std::shared_ptr<const EnvScenarios> Build(uint64_t k);
  };
  static void Run(std::shared_ptr<State> state);

  int64_t refresh_steps_ = 0;
  bool wait_ = true;
  std::shared_ptr<const EnvScenarios> fixed_;
  std::shared_ptr<State> state_;
};

}  // namespace wingman::worker
