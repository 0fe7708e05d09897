#include "worker/scenario_feed.h"

#include <chrono>
#include <stdexcept>

namespace wingman::worker {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr uint64_t kAhead = 2;      // windows planned ahead of the newest asked for
constexpr size_t kKeptWindows = 4;  // batches of one process ask for nearby windows

}  // namespace

ScenarioFeed::ScenarioFeed(std::shared_ptr<const EnvScenarios> set) : fixed_(std::move(set)) {
  if (!fixed_) throw std::invalid_argument("ScenarioFeed: no scenario set given");
}

ScenarioFeed::ScenarioFeed(PlanCity plan, EnvOptions env, int window, int64_t refresh_steps)
    : plan_(std::move(plan)), env_(std::move(env)), window_(window), refresh_steps_(refresh_steps) {
  if (!plan_) throw std::invalid_argument("ScenarioFeed: no planning function given");
  if (window < 1) throw std::invalid_argument("ScenarioFeed: window must be >= 1, got " + std::to_string(window));
  if (refresh_steps < 1) {
    throw std::invalid_argument("ScenarioFeed: refresh_steps must be >= 1, got " + std::to_string(refresh_steps));
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto first = Build(0);
  stats_.plan_s += Seconds(t0);
  windows_[0] = std::move(first);
  thread_ = std::thread([this] { Run(); });
}

ScenarioFeed::~ScenarioFeed() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

// Plans city k, appends it to the last cities and prepares the window that ends with it.
// Called for k = 0, 1, 2, ... in order, by one thread at a time.
std::shared_ptr<const EnvScenarios> ScenarioFeed::Build(uint64_t k) {
  std::vector<planner::Scenario> city = plan_(k);
  std::vector<planner::Scenario> all;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.cities;
    stats_.scenarios += city.size();
    cities_.emplace_back(k, std::move(city));
    while (static_cast<int>(cities_.size()) > window_) cities_.pop_front();
    for (const auto& [index, scenarios] : cities_) all.insert(all.end(), scenarios.begin(), scenarios.end());
  }
  return MakeEnvScenarios(std::move(all), env_);
}

void ScenarioFeed::Run() {
  for (uint64_t k = 1;; ++k) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // Up to kAhead windows ahead of the newest asked for.
      changed_.wait(lock, [&] { return stop_ || k <= wanted_ + kAhead; });
      if (stop_) return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<const EnvScenarios> w;
    try {
      w = Build(k);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      changed_.notify_all();
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.plan_s += Seconds(t0);
    windows_[k] = std::move(w);
    while (windows_.size() > kKeptWindows) windows_.erase(windows_.begin());
    changed_.notify_all();
  }
}

std::shared_ptr<const EnvScenarios> ScenarioFeed::Window(uint64_t k) {
  if (fixed_) return fixed_;
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  if (k > wanted_) {
    wanted_ = k;
    changed_.notify_all();
  }
  if (!windows_.empty() && k < windows_.begin()->first) {
    throw std::logic_error("ScenarioFeed: window " + std::to_string(k) + " was asked for after window " +
                           std::to_string(windows_.rbegin()->first));
  }
  changed_.wait(lock, [&] { return windows_.count(k) > 0 || error_ != nullptr; });
  if (!windows_.count(k)) std::rethrow_exception(error_);
  stats_.wait_s += Seconds(t0);
  ++stats_.windows;
  return windows_.at(k);
}

FeedStats ScenarioFeed::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace wingman::worker
