#include "worker/scenario_feed.h"

#include <time.h>

#include <chrono>
#include <stdexcept>

namespace wingman::worker {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU seconds of the calling thread: what planning took from the process, whatever else ran.
double ThreadCpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr uint64_t kAhead = 2;      // windows planned ahead of the newest asked for
constexpr size_t kKeptWindows = 4;  // batches of one process ask for nearby windows

}  // namespace

ScenarioFeed::ScenarioFeed(std::shared_ptr<const EnvScenarios> set) : fixed_(std::move(set)) {
  if (!fixed_) throw std::invalid_argument("ScenarioFeed: no scenario set given");
}

ScenarioFeed::ScenarioFeed(PlanCity plan, EnvOptions env, int window, int64_t refresh_steps, bool wait)
    : refresh_steps_(refresh_steps), wait_(wait), state_(std::make_shared<State>()) {
  if (!plan) throw std::invalid_argument("ScenarioFeed: no planning function given");
  if (window < 1) throw std::invalid_argument("ScenarioFeed: window must be >= 1, got " + std::to_string(window));
  if (refresh_steps < 1) {
    throw std::invalid_argument("ScenarioFeed: refresh_steps must be >= 1, got " + std::to_string(refresh_steps));
  }
  state_->plan = std::move(plan);
  state_->env = std::move(env);
  state_->window = window;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuSeconds();
  auto first = state_->Build(0);
  state_->stats.plan_s += Seconds(t0);
  state_->stats.plan_cpu_s += ThreadCpuSeconds() - cpu0;
  state_->windows[0] = std::move(first);
  std::thread(Run, state_).detach();
}

ScenarioFeed::~ScenarioFeed() {
  if (!state_) return;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->stop = true;
  }
  state_->changed.notify_all();
}

// Plans city k, appends it to the last cities and prepares the window that ends with it.
// Called for k = 0, 1, 2, ... in order, by one thread at a time.
std::shared_ptr<const EnvScenarios> ScenarioFeed::State::Build(uint64_t k) {
  std::vector<planner::Scenario> city = plan(k);
  std::vector<planner::Scenario> all;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.cities;
    stats.scenarios += city.size();
    cities.emplace_back(k, std::move(city));
    while (static_cast<int>(cities.size()) > window) cities.pop_front();
    for (const auto& [index, scenarios] : cities) all.insert(all.end(), scenarios.begin(), scenarios.end());
  }
  return MakeEnvScenarios(std::move(all), env);
}

void ScenarioFeed::Run(std::shared_ptr<State> s) {
  for (uint64_t k = 1;; ++k) {
    {
      std::unique_lock<std::mutex> lock(s->mutex);
      // Up to kAhead windows ahead of the newest asked for.
      s->changed.wait(lock, [&] { return s->stop || k <= s->wanted + kAhead; });
      if (s->stop) return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = ThreadCpuSeconds();
    std::shared_ptr<const EnvScenarios> w;
    try {
      w = s->Build(k);
    } catch (...) {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->error = std::current_exception();
      s->changed.notify_all();
      return;
    }
    std::lock_guard<std::mutex> lock(s->mutex);
    s->stats.plan_s += Seconds(t0);
    s->stats.plan_cpu_s += ThreadCpuSeconds() - cpu0;
    s->windows[k] = std::move(w);
    while (s->windows.size() > kKeptWindows) s->windows.erase(s->windows.begin());
    s->changed.notify_all();
  }
}

std::shared_ptr<const EnvScenarios> ScenarioFeed::Window(uint64_t k) {
  if (fixed_) return fixed_;
  State& s = *state_;
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(s.mutex);
  if (k > s.wanted) {
    s.wanted = k;
    s.changed.notify_all();
  }
  if (!s.windows.empty() && k < s.windows.begin()->first) {
    throw std::logic_error("ScenarioFeed: window " + std::to_string(k) + " was asked for after window " +
                           std::to_string(s.windows.rbegin()->first));
  }
  s.changed.wait(lock, [&] { return s.windows.count(k) > 0 || s.error != nullptr; });
  if (!s.windows.count(k)) std::rethrow_exception(s.error);
  s.stats.wait_s += Seconds(t0);
  ++s.stats.windows;
  return s.windows.at(k);
}

std::shared_ptr<const EnvScenarios> ScenarioFeed::Newest(uint64_t k, uint64_t* index) {
  if (fixed_) {
    *index = k;
    return fixed_;
  }
  State& s = *state_;
  std::lock_guard<std::mutex> lock(s.mutex);
  if (k > s.wanted) {
    s.wanted = k;
    s.changed.notify_all();
  }
  if (s.error) std::rethrow_exception(s.error);
  if (s.windows.empty() || s.windows.rbegin()->first < k) {
    ++s.stats.skipped;
    return nullptr;
  }
  ++s.stats.windows;
  *index = s.windows.rbegin()->first;
  return s.windows.rbegin()->second;
}

FeedStats ScenarioFeed::stats() const {
  if (!state_) return {};
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->stats;
}

}  // namespace wingman::worker
