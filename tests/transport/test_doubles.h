// Test doubles for the worker loop and the learner service: a trainer that counts what it is given
// and a policy that checks the weights it receives. They let the transport tests check every count
// exactly without the real networks.
#pragma once

#include <algorithm>
#include <atomic>

#include "transport/actor_learner.h"

namespace wingman::transport::testing {

class CountingTrainer final : public Trainer {
 public:
  void Observe(const TransitionBatch& b) override {
    transitions += b.count;
    for (int32_t a : b.actions) max_action = std::max(max_action, a);
  }
  bool Ready() const override { return transitions >= 128; }
  void Update() override { ++updates; }
  std::vector<float> Params() const override { return {static_cast<float>(updates), 1.f, 2.f}; }
  std::string Architecture() const override { return "counting:3"; }
  std::vector<std::pair<std::string, double>> TakeMetrics() override {
    return {{"updates", static_cast<double>(updates)}};
  }
  std::string Checkpoint(const std::string&, uint64_t) override { return ""; }

  uint64_t transitions = 0;
  uint64_t updates = 0;
  int32_t max_action = -1;
};

// Acts "always the last action" once it has weights of the expected architecture.
class CheckingPolicy final : public ActingPolicy {
 public:
  explicit CheckingPolicy(int num_actions) : num_actions_(num_actions) {}
  bool Load(const WeightsMessage& w, std::string* why) override {
    if (w.architecture != "counting:3" || w.params.size() != 3) {
      *why = "expected counting:3, got " + w.architecture;
      return false;
    }
    ++loads;
    return true;
  }
  int obs_dim() const override { return 0; }  // acts without looking at the observation
  int num_actions() const override { return num_actions_; }
  std::string architecture() const override { return "checking"; }
  void Act(const float*, int n, int32_t* actions) override {
    std::fill(actions, actions + n, num_actions_ - 1);
  }
  std::atomic<int> loads{0};

 private:
  int num_actions_;
};

}  // namespace wingman::transport::testing
