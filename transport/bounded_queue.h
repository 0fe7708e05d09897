// A bounded multi-producer / multi-consumer queue. Push blocks while the queue is full
// (back-pressure instead of silent loss); Close() wakes everyone and makes further pushes fail.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace wingman::transport {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity) {
    if (capacity == 0) throw std::invalid_argument("BoundedQueue: capacity must be > 0, got 0");
  }

  // Waits up to `timeout` for room. Returns false (and leaves `item` untouched) on timeout or
  // after Close().
  bool Push(T&& item, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!not_full_.wait_for(lock, timeout, [&] { return closed_ || items_.size() < capacity_; })) {
      return false;
    }
    if (closed_) return false;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  // Waits up to `timeout` until there is room (a Push would not wait) or the queue is closed;
  // true when there is room.
  bool WaitForRoom(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    not_full_.wait_for(lock, timeout, [&] { return closed_ || items_.size() < capacity_; });
    return !closed_ && items_.size() < capacity_;
  }

  // Moves up to `max_items` into `out` (appending); waits up to `timeout` for the first one.
  size_t PopMany(std::vector<T>* out, size_t max_items, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    not_empty_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); });
    size_t n = 0;
    while (!items_.empty() && n < max_items) {
      out->push_back(std::move(items_.front()));
      items_.pop_front();
      ++n;
    }
    if (n > 0) not_full_.notify_all();
    return n;
  }

  void Close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_full_.notify_all();
    not_empty_.notify_all();
  }

  size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  size_t capacity() const { return capacity_; }
  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  std::deque<T> items_;
  bool closed_ = false;
};

}  // namespace wingman::transport
