// Polling with a bound, for the transport tests that wait for DDS discovery and delivery.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace wingman::transport::testing {

// Polls `done` until it holds or 30 s passed (a bound against hanging, not a timing assertion).
inline bool WaitFor(const std::function<bool()>& done) {
  using namespace std::chrono_literals;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

}  // namespace wingman::transport::testing
